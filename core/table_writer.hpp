// Small writers for run outputs: CSV tables with units in the column names, and JSON
// documents. Numbers are written with 17 significant digits (round-trip exact), so outputs
// are bit-comparable between runs.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <variant>
#include <vector>

namespace dembeam {

/// Format a double round-trip exactly ("%.17g"); non-finite values become "nan"/"inf"/"-inf".
std::string format_double(double v);

/// A CSV table built in memory and written at once (header row = column names with units,
/// e.g. "z_m", "M_Nm").
class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> columns);
  /// Append one row; its size must equal the number of columns.
  void add_row(const std::vector<double>& values);
  /// Append a row whose cells are already text (labels mixed with numbers).
  void add_text_row(const std::vector<std::string>& cells);
  std::string str() const;
  std::size_t rows() const { return rows_.size(); }
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> rows_;
};

/// A JSON value (null, bool, number, string, array, object with keys kept in insertion order).
class Json {
 public:
  using Array = std::vector<Json>;
  using Object = std::vector<std::pair<std::string, Json>>;

  Json() : v_(nullptr) {}
  Json(std::nullptr_t) : v_(nullptr) {}
  Json(bool b) : v_(b) {}
  Json(double d) : v_(d) {}
  Json(int i) : v_(static_cast<double>(i)) {}
  Json(long i) : v_(static_cast<double>(i)) {}
  Json(long long i) : v_(static_cast<double>(i)) {}
  Json(unsigned long i) : v_(static_cast<double>(i)) {}
  Json(unsigned long long i) : v_(static_cast<double>(i)) {}
  Json(const char* s) : v_(std::string(s)) {}
  Json(std::string s) : v_(std::move(s)) {}
  Json(const std::vector<double>& a);
  static Json array() { Json j; j.v_ = Array{}; return j; }
  static Json object() { Json j; j.v_ = Object{}; return j; }

  /// Object access: inserts the key if missing (the value becomes an object if it was null).
  Json& operator[](const std::string& key);
  /// Array append (the value becomes an array if it was null).
  void push_back(Json v);

  std::string dump(int indent = 2) const;

 private:
  void dump_to(std::string& out, int indent, int level) const;
  std::variant<std::nullptr_t, bool, double, std::string, Array, Object> v_;
};

}  // namespace dembeam
