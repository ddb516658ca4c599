#include "core/problem.hpp"

#include <sstream>
#include <utility>

namespace dembeam {

std::string Problem::str() const {
  std::ostringstream os;
  os << file;
  if (line > 0) os << ":" << line;
  os << ": ";
  if (!key.empty()) {
    os << "key '" << key << "'";
    if (!value.empty()) os << " = " << value;
    os << ": ";
  }
  os << rule;
  return os.str();
}

Problem Problem::of(std::string key, std::string value, std::string rule) {
  Problem p;
  p.key = std::move(key);
  p.value = std::move(value);
  p.rule = std::move(rule);
  return p;
}

std::string format_problems(const std::vector<Problem>& problems) {
  std::ostringstream os;
  for (const Problem& p : problems) os << "  " << p.key << " = " << p.value << ": " << p.rule << "\n";
  return os.str();
}

}  // namespace dembeam
