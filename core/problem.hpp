// The one vocabulary of validation: a Problem names the broken rule of one input value (file,
// line, key, value, rule). The case loaders (core/toml_reader.hpp) fill every field; a spec's
// own validate() (dem/, coupling/) knows no file and fills key, value and rule (Problem::of),
// and the loader that called it reports the problem on the key of its input file.
#pragma once

#include <string>
#include <vector>

namespace dembeam {

/// One problem found in an input file, or in a spec's validation.
struct Problem {
  std::string file;   ///< path as given ("" for a spec's validation)
  int line = 0;       ///< 1-based; 0 when unknown (e.g. a missing key: the table's line)
  std::string key;    ///< dotted key path, e.g. "pile.sections[1].diameter_m"
  std::string value;  ///< the offending value as text ("" when missing)
  std::string rule;   ///< the rule broken, e.g. "must be > 0"
  /// "file:line: key 'key' = value: rule" (the loaders' form).
  std::string str() const;
  /// A problem of a spec's validation: key, value and rule, no file or line.
  static Problem of(std::string key, std::string value, std::string rule);
};

/// A spec's problems, one line each ("  key = value: rule"), for the message of a refused spec.
std::string format_problems(const std::vector<Problem>& problems);

}  // namespace dembeam
