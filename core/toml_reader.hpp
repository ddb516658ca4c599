// Reading a TOML case file into typed structs, validated once, with every problem collected.
//
// A `TomlSection` wraps one TOML table. Each getter records the key as known, converts it, and
// on a wrong type or a broken rule adds a Problem (file, line, key, value, rule) to the shared
// ValidationReport instead of throwing, so *all* problems of a file are reported together.
// `finish()` reports every key of the table that no getter asked for (unknown keys; typos).
// After loading, the caller checks report.ok(); kernels never see an unchecked value.
#pragma once

#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "core/problem.hpp"


namespace dembeam {

/// All problems of one input, in the order found.
class ValidationReport {
 public:
  void add(Problem p) { problems_.push_back(std::move(p)); }
  bool ok() const { return problems_.empty(); }
  const std::vector<Problem>& problems() const { return problems_; }
  /// True when `key` ("section.key") has a problem already.
  bool has(const std::string& key) const {
    for (const Problem& p : problems_)
      if (p.key == key) return true;
    return false;
  }
  /// One line per problem, preceded by a count line.
  std::string str() const;

 private:
  std::vector<Problem> problems_;
};

/// A numeric rule: `check` returns "" when `v` passes, else the rule text ("must be > 0").
/// Infinite values are refused ("must be finite") unless `allow_inf`.
struct NumberRule {
  std::function<std::string(double v)> check;
  bool allow_inf = false;
};
NumberRule positive();                           ///< v > 0
NumberRule non_negative();                       ///< v >= 0
NumberRule in_open(double lo, double hi);        ///< lo < v < hi
NumberRule in_closed(double lo, double hi);      ///< lo <= v <= hi
NumberRule at_least(double lo);                  ///< v >= lo
NumberRule any_number();                         ///< finite (always applied)
NumberRule any_including_inf();                  ///< not NaN; ±inf allowed

/// A view of one TOML table inside a document. Cheap to copy; refers to the parsed document
/// and the report, which must outlive it.
class TomlSection {
 public:
  TomlSection(const toml::table* table, std::string path, std::string file,
              ValidationReport* report, int line);

  bool present() const { return table_ != nullptr; }
  const std::string& path() const { return path_; }
  int line() const { return line_; }
  bool has(const std::string& key) const;

  /// Required number; adds "required key missing" when absent. Returns NaN on any problem.
  double number(const std::string& key, const NumberRule& rule = any_number());
  /// Optional number with default (the default is not checked against the rule).
  double number_or(const std::string& key, double def, const NumberRule& rule = any_number());
  /// Integer (TOML integer) with inclusive bounds.
  long integer_or(const std::string& key, long def, long lo, long hi);
  long integer(const std::string& key, long lo, long hi);
  bool boolean_or(const std::string& key, bool def);
  std::string string(const std::string& key);
  std::string string_or(const std::string& key, const std::string& def);
  /// A string that must be one of `choices`; returns def (or "" when required) on a problem.
  std::string choice(const std::string& key, const std::vector<std::string>& choices);
  std::string choice_or(const std::string& key, const std::vector<std::string>& choices,
                        const std::string& def);
  /// Array of numbers (integers accepted), each checked by `rule`. Empty when absent.
  std::vector<double> numbers(const std::string& key, const NumberRule& rule = any_number());
  /// Sub-table; not present() when absent (required = true adds a problem then).
  TomlSection section(const std::string& key, bool required = false);
  /// Array of tables ([[key]]); empty when absent.
  std::vector<TomlSection> sections(const std::string& key);

  /// Add a problem about `key` of this table (cross-field rules).
  void problem(const std::string& key, const std::string& value, const std::string& rule) const;
  /// Report every key of this table that no getter asked for. Call once per section.
  void finish();

 private:
  const toml::node* get(const std::string& key);
  void mark(const std::string& key);  ///< records `key` as known (and to an active KeyRecorder)
  int line_of(const toml::node* n) const;
  std::string key_path(const std::string& key) const;

  const toml::table* table_;
  std::string path_;
  std::string file_;
  ValidationReport* report_;
  int line_;
  std::shared_ptr<std::set<std::string>> used_;
};

/// The keys a loader knows, found by asking it: while a KeyRecorder is alive on a thread, every
/// key a TomlSection getter on that thread asks for (present in the file or not) is recorded
/// with its file, as a dotted path with the array indices left out ("pile.sections[].length_m"),
/// and so are the values a choice getter allows. The getters behave exactly as without it.
/// Used by the test that checks cases/README*.md against the loaders.
class KeyRecorder {
 public:
  KeyRecorder();
  ~KeyRecorder();
  KeyRecorder(const KeyRecorder&) = delete;
  KeyRecorder& operator=(const KeyRecorder&) = delete;
  /// The innermost recorder alive on this thread, or nullptr.
  static KeyRecorder* active();

  void record(const std::string& file, const std::string& path);
  void record_choices(const std::string& file, const std::string& path,
                      const std::vector<std::string>& values);

  std::map<std::string, std::set<std::string>> keys;  ///< file -> key paths asked for
  std::map<std::string, std::map<std::string, std::set<std::string>>> choices;  ///< file -> path -> allowed values

 private:
  KeyRecorder* previous_;
};

/// A parsed TOML document plus its report. Never throws for bad input: unreadable files,
/// directories, empty files, binary data and syntax errors become Problems.
class TomlDocument {
 public:
  /// Read and parse `file`.
  static std::unique_ptr<TomlDocument> load_file(const std::filesystem::path& file);
  /// Parse text (tests, fuzzing); `name` stands in for the file name in messages.
  static std::unique_ptr<TomlDocument> load_string(const std::string& text,
                                                   const std::string& name);
  ~TomlDocument();

  bool parsed() const { return root_ != nullptr; }
  TomlSection root();
  ValidationReport& report() { return report_; }
  const std::string& file() const { return file_; }

 private:
  TomlDocument() = default;
  std::string file_;
  std::unique_ptr<toml::table> root_;
  ValidationReport report_;
};

}  // namespace dembeam
