#include "core/toml_reader.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/table_writer.hpp"

namespace dembeam {
namespace fs = std::filesystem;

std::string ValidationReport::str() const {
  std::ostringstream os;
  os << problems_.size() << (problems_.size() == 1 ? " problem" : " problems")
     << " in the input:\n";
  for (const auto& p : problems_) os << "  " << p.str() << "\n";
  return os.str();
}

namespace {
std::string num_text(double v) {
  std::string s = format_double(v);
  return s;
}
}  // namespace

NumberRule positive() {
  return {[](double v) { return v > 0 ? std::string() : std::string("must be > 0"); }};
}
NumberRule non_negative() {
  return {[](double v) { return v >= 0 ? std::string() : std::string("must be >= 0"); }};
}
NumberRule in_open(double lo, double hi) {
  return {[lo, hi](double v) {
    return (v > lo && v < hi) ? std::string()
                              : "must be in the open interval (" + num_text(lo) + ", " +
                                    num_text(hi) + ")";
  }};
}
NumberRule in_closed(double lo, double hi) {
  return {[lo, hi](double v) {
    return (v >= lo && v <= hi)
               ? std::string()
               : "must be in [" + num_text(lo) + ", " + num_text(hi) + "]";
  }};
}
NumberRule at_least(double lo) {
  return {[lo](double v) { return v >= lo ? std::string() : "must be >= " + num_text(lo); }};
}
NumberRule any_number() {
  return {[](double) { return std::string(); }};
}
NumberRule any_including_inf() {
  return {[](double) { return std::string(); }, true};
}

TomlSection::TomlSection(const toml::table* table, std::string path, std::string file,
                         ValidationReport* report, int line)
    : table_(table),
      path_(std::move(path)),
      file_(std::move(file)),
      report_(report),
      line_(line),
      used_(std::make_shared<std::set<std::string>>()) {}

bool TomlSection::has(const std::string& key) const {
  return table_ && table_->contains(key);
}

std::string TomlSection::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

int TomlSection::line_of(const toml::node* n) const {
  if (n && n->source().begin.line > 0) return static_cast<int>(n->source().begin.line);
  return line_;
}

void TomlSection::mark(const std::string& key) {
  used_->insert(key);
  if (KeyRecorder* r = KeyRecorder::active()) r->record(file_, key_path(key));
}

const toml::node* TomlSection::get(const std::string& key) {
  mark(key);
  if (!table_) return nullptr;
  return table_->get(key);
}

void TomlSection::problem(const std::string& key, const std::string& value,
                          const std::string& rule) const {
  const toml::node* n = table_ ? table_->get(key) : nullptr;
  report_->add({file_, line_of(n), key_path(key), value, rule});
}

namespace {
std::string node_text(const toml::node& n) {
  std::ostringstream os;
  if (n.is_table())
    os << "(a table)";
  else if (n.is_array())
    os << "(an array)";
  else
    n.visit([&os](auto&& v) {
      if constexpr (toml::is_string<decltype(v)>)
        os << '"' << v.get() << '"';
      else
        os << v;
    });
  std::string s = os.str();
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}
const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
}
}  // namespace

double TomlSection::number_or(const std::string& key, double def, const NumberRule& rule) {
  const toml::node* n = get(key);
  if (!n) return def;
  double v;
  if (auto i = n->as_integer())
    v = static_cast<double>(i->get());
  else if (auto f = n->as_floating_point())
    v = f->get();
  else {
    report_->add({file_, line_of(n), key_path(key), node_text(*n),
                  std::string("must be a number, not ") + type_name(*n)});
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (std::isnan(v)) {
    report_->add({file_, line_of(n), key_path(key), "nan", "must be a number, not NaN"});
    return v;
  }
  std::string broken = (std::isinf(v) && !rule.allow_inf) ? "must be finite" : rule.check(v);
  if (!broken.empty()) {
    report_->add({file_, line_of(n), key_path(key), node_text(*n), broken});
    return std::numeric_limits<double>::quiet_NaN();
  }
  return v;
}

double TomlSection::number(const std::string& key, const NumberRule& rule) {
  if (!has(key)) {
    mark(key);
    report_->add({file_, line_, key_path(key), "", "required key is missing"});
    return std::numeric_limits<double>::quiet_NaN();
  }
  return number_or(key, std::numeric_limits<double>::quiet_NaN(), rule);
}

long TomlSection::integer_or(const std::string& key, long def, long lo, long hi) {
  const toml::node* n = get(key);
  if (!n) return def;
  auto i = n->as_integer();
  if (!i) {
    report_->add({file_, line_of(n), key_path(key), node_text(*n),
                  std::string("must be an integer, not ") + type_name(*n)});
    return def;
  }
  long v = static_cast<long>(i->get());
  if (v < lo || v > hi) {
    report_->add({file_, line_of(n), key_path(key), std::to_string(v),
                  "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                      "]"});
    return def;
  }
  return v;
}

long TomlSection::integer(const std::string& key, long lo, long hi) {
  if (!has(key)) {
    mark(key);
    report_->add({file_, line_, key_path(key), "", "required key is missing"});
    return lo;
  }
  return integer_or(key, lo, lo, hi);
}

bool TomlSection::boolean_or(const std::string& key, bool def) {
  const toml::node* n = get(key);
  if (!n) return def;
  auto b = n->as_boolean();
  if (!b) {
    report_->add({file_, line_of(n), key_path(key), node_text(*n),
                  std::string("must be true or false, not ") + type_name(*n)});
    return def;
  }
  return b->get();
}

std::string TomlSection::string_or(const std::string& key, const std::string& def) {
  const toml::node* n = get(key);
  if (!n) return def;
  auto s = n->as_string();
  if (!s) {
    report_->add({file_, line_of(n), key_path(key), node_text(*n),
                  std::string("must be a string, not ") + type_name(*n)});
    return def;
  }
  return s->get();
}

std::string TomlSection::string(const std::string& key) {
  if (!has(key)) {
    mark(key);
    report_->add({file_, line_, key_path(key), "", "required key is missing"});
    return {};
  }
  return string_or(key, {});
}

namespace {
std::string choices_text(const std::vector<std::string>& choices) {
  std::string s = "must be one of";
  for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", \"" : " \"") + choices[i] + "\"";
  return s;
}
}  // namespace

std::string TomlSection::choice_or(const std::string& key, const std::vector<std::string>& choices,
                                   const std::string& def) {
  if (KeyRecorder* r = KeyRecorder::active()) r->record_choices(file_, key_path(key), choices);
  if (!has(key)) {
    mark(key);
    return def;
  }
  const toml::node* n = table_->get(key);
  std::string v = string_or(key, def);
  if (!n->is_string()) return def;
  for (const auto& c : choices)
    if (c == v) return v;
  report_->add({file_, line_of(n), key_path(key), '"' + v + '"', choices_text(choices)});
  return def;
}

std::string TomlSection::choice(const std::string& key, const std::vector<std::string>& choices) {
  if (KeyRecorder* r = KeyRecorder::active()) r->record_choices(file_, key_path(key), choices);
  if (!has(key)) {
    mark(key);
    report_->add({file_, line_, key_path(key), "", "required key is missing; " +
                                                       choices_text(choices)});
    return {};
  }
  return choice_or(key, choices, {});
}

std::vector<double> TomlSection::numbers(const std::string& key, const NumberRule& rule) {
  const toml::node* n = get(key);
  std::vector<double> out;
  if (!n) return out;
  auto arr = n->as_array();
  if (!arr) {
    report_->add({file_, line_of(n), key_path(key), node_text(*n),
                  std::string("must be an array of numbers, not ") + type_name(*n)});
    return out;
  }
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    std::string kp = key_path(key) + "[" + std::to_string(i) + "]";
    double v;
    if (auto iv = e.as_integer())
      v = static_cast<double>(iv->get());
    else if (auto fv = e.as_floating_point())
      v = fv->get();
    else {
      report_->add({file_, line_of(&e), kp, node_text(e),
                    std::string("must be a number, not ") + type_name(e)});
      continue;
    }
    std::string broken = std::isfinite(v) ? rule.check(v) : std::string("must be finite");
    if (!broken.empty()) {
      report_->add({file_, line_of(&e), kp, node_text(e), broken});
      continue;
    }
    out.push_back(v);
  }
  return out;
}

TomlSection TomlSection::section(const std::string& key, bool required) {
  const toml::node* n = get(key);
  if (!n) {
    if (required) report_->add({file_, line_, key_path(key), "", "required table is missing"});
    return TomlSection(nullptr, key_path(key), file_, report_, line_);
  }
  auto t = n->as_table();
  if (!t) {
    report_->add({file_, line_of(n), key_path(key), node_text(*n),
                  std::string("must be a table, not ") + type_name(*n)});
    return TomlSection(nullptr, key_path(key), file_, report_, line_of(n));
  }
  return TomlSection(t, key_path(key), file_, report_, line_of(n));
}

std::vector<TomlSection> TomlSection::sections(const std::string& key) {
  const toml::node* n = get(key);
  std::vector<TomlSection> out;
  if (!n) return out;
  auto arr = n->as_array();
  if (!arr) {
    report_->add({file_, line_of(n), key_path(key), node_text(*n),
                  std::string("must be an array of tables ([[") + key_path(key) + "]]), not " +
                      type_name(*n)});
    return out;
  }
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    std::string kp = key_path(key) + "[" + std::to_string(i) + "]";
    if (auto t = e.as_table())
      out.emplace_back(t, kp, file_, report_, line_of(&e));
    else
      report_->add({file_, line_of(&e), kp, node_text(e),
                    std::string("must be a table, not ") + type_name(e)});
  }
  return out;
}

void TomlSection::finish() {
  if (!table_) return;
  for (const auto& [k, v] : *table_) {
    std::string key(k.str());
    if (!used_->count(key))
      report_->add({file_, line_of(&v), key_path(key), node_text(v),
                    "unknown key (not part of the case schema; misspelt?)"});
  }
}

// ---------------------------------------------------------------------------------------------

namespace {
thread_local KeyRecorder* g_recorder = nullptr;

// "pile.sections[1].diameter_m" -> "pile.sections[].diameter_m"
std::string without_indices(const std::string& path) {
  std::string out;
  for (std::size_t i = 0; i < path.size(); ++i) {
    out += path[i];
    if (path[i] == '[') {
      while (i + 1 < path.size() && path[i + 1] != ']') ++i;
    }
  }
  return out;
}
}  // namespace

KeyRecorder::KeyRecorder() : previous_(g_recorder) { g_recorder = this; }
KeyRecorder::~KeyRecorder() { g_recorder = previous_; }
KeyRecorder* KeyRecorder::active() { return g_recorder; }

void KeyRecorder::record(const std::string& file, const std::string& path) {
  keys[file].insert(without_indices(path));
}

void KeyRecorder::record_choices(const std::string& file, const std::string& path,
                                 const std::vector<std::string>& values) {
  auto& c = choices[file][without_indices(path)];
  c.insert(values.begin(), values.end());
}

// ---------------------------------------------------------------------------------------------

TomlDocument::~TomlDocument() = default;

TomlSection TomlDocument::root() {
  return TomlSection(root_.get(), "", file_, &report_, 1);
}

std::unique_ptr<TomlDocument> TomlDocument::load_string(const std::string& text,
                                                        const std::string& name) {
  std::unique_ptr<TomlDocument> doc(new TomlDocument());
  doc->file_ = name;
  auto fail = [&](int line, const std::string& rule) {
    doc->report_.add({name, line, "", "", rule});
    return std::move(doc);
  };
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    return fail(0, "the file is empty (a case file needs at least a [case] table)");
  if (text.find('\0') != std::string::npos)
    return fail(0, "the file is not text (it contains NUL bytes): not a TOML case file");
  try {
    toml::table t = toml::parse(text, std::string_view(name));
    doc->root_ = std::make_unique<toml::table>(std::move(t));
  } catch (const toml::parse_error& e) {
    std::string what(e.description());
    return fail(static_cast<int>(e.source().begin.line), "TOML syntax error: " + what);
  }
  return doc;
}

std::unique_ptr<TomlDocument> TomlDocument::load_file(const fs::path& file) {
  std::error_code ec;
  auto fail = [&](const std::string& rule) {
    std::unique_ptr<TomlDocument> doc(new TomlDocument());
    doc->file_ = file.string();
    doc->report_.add({file.string(), 0, "", "", rule});
    return doc;
  };
  if (!fs::exists(file, ec)) return fail("no such file");
  if (fs::is_directory(file, ec)) return fail("is a directory, not a case file");
  if (!fs::is_regular_file(file, ec)) return fail("is not a regular file");
  std::ifstream in(file, std::ios::binary);
  if (!in) return fail("cannot be opened for reading (permissions?)");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return fail("could not be read");
  constexpr std::size_t kMaxCaseFile = 64u << 20;
  std::string text = ss.str();
  if (text.size() > kMaxCaseFile) return fail("is larger than 64 MiB: not a case file");
  return load_string(text, file.string());
}

}  // namespace dembeam
