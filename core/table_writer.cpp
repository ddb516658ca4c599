#include "core/table_writer.hpp"

#include <cmath>
#include <cstdio>

#include "core/check.hpp"

namespace dembeam {

std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

CsvTable::CsvTable(std::vector<std::string> columns) : columns_(std::move(columns)) {}

void CsvTable::add_row(const std::vector<double>& values) {
  DB_CHECK(values.size() == columns_.size(),
           "row of " << values.size() << " values for " << columns_.size() << " columns");
  std::vector<std::string> cells;
  cells.reserve(values.size());
  for (double v : values) cells.push_back(format_double(v));
  rows_.push_back(std::move(cells));
}

void CsvTable::add_text_row(const std::vector<std::string>& cells) {
  DB_CHECK(cells.size() == columns_.size(),
           "row of " << cells.size() << " cells for " << columns_.size() << " columns");
  rows_.push_back(cells);
}

std::string CsvTable::str() const {
  std::string out;
  auto line = [&out](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i) out += ',';
      out += cells[i];
    }
    out += '\n';
  };
  line(columns_);
  for (const auto& r : rows_) line(r);
  return out;
}

Json::Json(const std::vector<double>& a) : v_(Array{}) {
  auto& arr = std::get<Array>(v_);
  arr.reserve(a.size());
  for (double x : a) arr.emplace_back(x);
}

Json& Json::operator[](const std::string& key) {
  if (std::holds_alternative<std::nullptr_t>(v_)) v_ = Object{};
  DB_CHECK(std::holds_alternative<Object>(v_), "JSON value is not an object (key " << key << ")");
  auto& obj = std::get<Object>(v_);
  for (auto& kv : obj)
    if (kv.first == key) return kv.second;
  obj.emplace_back(key, Json());
  return obj.back().second;
}

void Json::push_back(Json v) {
  if (std::holds_alternative<std::nullptr_t>(v_)) v_ = Array{};
  DB_CHECK(std::holds_alternative<Array>(v_), "JSON value is not an array");
  std::get<Array>(v_).push_back(std::move(v));
}

namespace {
void escape(std::string& out, const std::string& s) {
  out += '"';
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  out += '"';
}
}  // namespace

void Json::dump_to(std::string& out, int indent, int level) const {
  auto newline = [&](int lv) {
    if (indent <= 0) return;
    out += '\n';
    out.append(static_cast<std::size_t>(indent * lv), ' ');
  };
  if (std::holds_alternative<std::nullptr_t>(v_)) {
    out += "null";
  } else if (auto b = std::get_if<bool>(&v_)) {
    out += *b ? "true" : "false";
  } else if (auto d = std::get_if<double>(&v_)) {
    // JSON has no NaN/Inf: write null for them (documented in the summary schema).
    out += std::isfinite(*d) ? format_double(*d) : "null";
  } else if (auto s = std::get_if<std::string>(&v_)) {
    escape(out, *s);
  } else if (auto a = std::get_if<Array>(&v_)) {
    out += '[';
    bool scalar_only = true;
    for (const auto& e : *a)
      if (std::holds_alternative<Array>(e.v_) || std::holds_alternative<Object>(e.v_))
        scalar_only = false;
    for (std::size_t i = 0; i < a->size(); ++i) {
      if (i) out += scalar_only ? ", " : ",";
      if (!scalar_only) newline(level + 1);
      (*a)[i].dump_to(out, indent, level + 1);
    }
    if (!scalar_only && !a->empty()) newline(level);
    out += ']';
  } else {
    const auto& o = std::get<Object>(v_);
    out += '{';
    for (std::size_t i = 0; i < o.size(); ++i) {
      if (i) out += ',';
      newline(level + 1);
      escape(out, o[i].first);
      out += indent > 0 ? ": " : ":";
      o[i].second.dump_to(out, indent, level + 1);
    }
    if (!o.empty()) newline(level);
    out += '}';
  }
}

std::string Json::dump(int indent) const {
  std::string out;
  dump_to(out, indent, 0);
  out += '\n';
  return out;
}

}  // namespace dembeam
