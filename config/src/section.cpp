#include "section.hpp"

#include <fstream>
#include <sstream>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace rotorlab::config::detail {
namespace {

int LineOf(const toml::node& node, int fallback) {
  const auto& src = node.source();
  return src.begin.line > 0 ? static_cast<int>(src.begin.line) : fallback;
}

std::string RangeText(double min, double max, const char* unit) {
  std::ostringstream s;
  s << "a number";
  const bool has_min = min > -std::numeric_limits<double>::infinity();
  const bool has_max = max < std::numeric_limits<double>::infinity();
  if (has_min && has_max) s << " in [" << min << ", " << max << "]";
  else if (has_min) s << " >= " << min;
  else if (has_max) s << " <= " << max;
  if (unit != nullptr && *unit != '\0') s << " (" << unit << ")";
  return s.str();
}

}  // namespace

std::string Describe(const toml::node& node) {
  std::ostringstream s;
  switch (node.type()) {
    case toml::node_type::string: s << "string \"" << *node.value<std::string>() << "\""; break;
    case toml::node_type::integer: s << "integer " << *node.value<int64_t>(); break;
    case toml::node_type::floating_point: s << "float " << *node.value<double>(); break;
    case toml::node_type::boolean: s << "boolean " << (*node.value<bool>() ? "true" : "false"); break;
    case toml::node_type::array: s << "an array"; break;
    case toml::node_type::table: s << "a table"; break;
    default: s << "a date/time"; break;
  }
  return s.str();
}

Section::Section(const toml::table* table, std::string path, const std::string* file, int line)
    : table_(table), path_(std::move(path)), file_(file), line_(table != nullptr ? LineOf(*table, line) : line) {}

bool Section::has(const std::string& key) const { return table_ != nullptr && table_->contains(key); }
bool Section::is_array(const std::string& key) const { return table_ != nullptr && table_->get(key) != nullptr && table_->get(key)->is_array(); }

const toml::node* Section::Lookup(const std::string& key) {
  read_.push_back(key);
  return table_ != nullptr ? table_->get(key) : nullptr;
}

const toml::node* Section::Raw(const std::string& key) { return Lookup(key); }

void Section::Fail(const std::string& key, const std::string& message) const {
  throw ConfigError(*file_, line_, key.empty() ? path_ : KeyPath(key), message);
}

void Section::FailAt(const toml::node& node, const std::string& key, const std::string& message) const {
  throw ConfigError(*file_, LineOf(node, line_), KeyPath(key), message);
}

double Section::Number(const std::string& key, std::optional<double> fallback, double min, double max, const char* unit) {
  const toml::node* node = Lookup(key);
  if (node == nullptr) {
    if (!fallback) Fail(key, "missing; expected " + RangeText(min, max, unit));
    return *fallback;
  }
  std::optional<double> v;
  if (node->is_floating_point()) v = *node->value<double>();
  if (node->is_integer()) v = static_cast<double>(*node->value<int64_t>());
  if (!v) FailAt(*node, key, "expected " + RangeText(min, max, unit) + ", got " + Describe(*node));
  if (!std::isfinite(*v) || *v < min || *v > max) FailAt(*node, key, "expected " + RangeText(min, max, unit) + ", got " + Describe(*node));
  return *v;
}

int Section::Integer(const std::string& key, std::optional<int> fallback, int min, int max) {
  const toml::node* node = Lookup(key);
  const std::string expected = "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (node == nullptr) {
    if (!fallback) Fail(key, "missing; expected " + expected);
    return *fallback;
  }
  if (!node->is_integer()) FailAt(*node, key, "expected " + expected + ", got " + Describe(*node));
  const int64_t v = *node->value<int64_t>();
  if (v < min || v > max) FailAt(*node, key, "expected " + expected + ", got " + Describe(*node));
  return static_cast<int>(v);
}

bool Section::Bool(const std::string& key, std::optional<bool> fallback) {
  const toml::node* node = Lookup(key);
  if (node == nullptr) {
    if (!fallback) Fail(key, "missing; expected true or false");
    return *fallback;
  }
  if (!node->is_boolean()) FailAt(*node, key, "expected true or false, got " + Describe(*node));
  return *node->value<bool>();
}

std::string Section::String(const std::string& key, std::optional<std::string> fallback, const std::vector<std::string>& choices) {
  const toml::node* node = Lookup(key);
  std::string expected = "a string";
  if (!choices.empty()) {
    expected = "one of";
    for (size_t i = 0; i < choices.size(); ++i) expected += (i == 0 ? " \"" : ", \"") + choices[i] + "\"";
  }
  if (node == nullptr) {
    if (!fallback) Fail(key, "missing; expected " + expected);
    return *fallback;
  }
  if (!node->is_string()) FailAt(*node, key, "expected " + expected + ", got " + Describe(*node));
  std::string v = *node->value<std::string>();
  if (!choices.empty() && std::find(choices.begin(), choices.end(), v) == choices.end()) {
    FailAt(*node, key, "expected " + expected + ", got " + Describe(*node));
  }
  return v;
}

std::string Section::Identifier(const std::string& key, std::optional<std::string> fallback) {
  const toml::node* node = table_ != nullptr ? table_->get(key) : nullptr;
  std::string v = String(key, std::move(fallback));
  const bool valid = !v.empty() && v.size() <= 48 && std::all_of(v.begin(), v.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
  if (!valid) {
    const std::string msg = "expected a name of 1-48 characters from [a-z0-9_-], got \"" + v + "\"";
    if (node != nullptr) FailAt(*node, key, msg);
    Fail(key, msg);
  }
  return v;
}

std::vector<double> Section::Numbers(const std::string& key, std::optional<std::vector<double>> fallback, size_t min_len, size_t max_len) {
  const toml::node* node = Lookup(key);
  const std::string expected = "an array of " + std::to_string(min_len) + (min_len == max_len ? "" : " to " + std::to_string(max_len)) + " numbers";
  if (node == nullptr) {
    if (!fallback) Fail(key, "missing; expected " + expected);
    return *fallback;
  }
  const toml::array* arr = node->as_array();
  if (arr == nullptr) FailAt(*node, key, "expected " + expected + ", got " + Describe(*node));
  std::vector<double> out;
  for (const toml::node& el : *arr) {
    std::optional<double> v;
    if (el.is_floating_point()) v = *el.value<double>();
    if (el.is_integer()) v = static_cast<double>(*el.value<int64_t>());
    if (!v || !std::isfinite(*v)) FailAt(el, key, "expected " + expected + ", found element " + Describe(el));
    out.push_back(*v);
  }
  if (out.size() < min_len || out.size() > max_len) {
    FailAt(*node, key, "expected " + expected + ", got " + std::to_string(out.size()));
  }
  return out;
}

std::vector<std::string> Section::Strings(const std::string& key, std::optional<std::vector<std::string>> fallback, size_t max_len) {
  const toml::node* node = Lookup(key);
  const std::string expected = "an array of at most " + std::to_string(max_len) + " non-empty strings";
  if (node == nullptr) {
    if (!fallback) Fail(key, "missing; expected " + expected);
    return *fallback;
  }
  const toml::array* arr = node->as_array();
  if (arr == nullptr) FailAt(*node, key, "expected " + expected + ", got " + Describe(*node));
  std::vector<std::string> out;
  for (const toml::node& el : *arr) {
    const auto v = el.value<std::string>();
    if (!el.is_string() || !v || v->empty()) FailAt(el, key, "expected " + expected + ", found element " + Describe(el));
    out.push_back(*v);
  }
  if (out.size() > max_len) FailAt(*node, key, "expected " + expected + ", got " + std::to_string(out.size()));
  return out;
}

Section Section::Table(const std::string& key) {
  const toml::node* node = Lookup(key);
  if (node != nullptr && !node->is_table()) FailAt(*node, key, "expected a table, got " + Describe(*node));
  return Section(node != nullptr ? node->as_table() : nullptr, KeyPath(key), file_, line_);
}

std::vector<Section> Section::TableArray(const std::string& key) {
  const toml::node* node = Lookup(key);
  std::vector<Section> out;
  if (node == nullptr) return out;
  const toml::array* arr = node->as_array();
  if (arr == nullptr || !arr->is_array_of_tables()) FailAt(*node, key, "expected an array of tables [[" + KeyPath(key) + "]], got " + Describe(*node));
  for (size_t i = 0; i < arr->size(); ++i) {
    const toml::node& el = *arr->get(i);
    out.emplace_back(el.as_table(), KeyPath(key) + "[" + std::to_string(i) + "]", file_, LineOf(el, line_));
  }
  return out;
}

std::vector<Setting> Section::Settings(const std::vector<std::string>& skip) {
  std::vector<Setting> out;
  for (const std::string& key : Keys()) {
    if (std::find(skip.begin(), skip.end(), key) != skip.end()) continue;
    const toml::node* node = Raw(key);
    Setting s;
    s.key = key;
    s.line = LineOf(*node, line_);
    if (node->is_floating_point()) s.value = *node->value<double>();
    else if (node->is_integer()) s.value = static_cast<double>(*node->value<int64_t>());
    else if (node->is_boolean()) s.value = *node->value<bool>();
    else if (node->is_string()) s.value = *node->value<std::string>();
    else if (node->is_array()) s.value = Numbers(key, std::nullopt, 1, 256);
    else FailAt(*node, key, "expected a number, boolean, string or array of numbers, got " + Describe(*node));
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<std::string> Section::Keys() const {
  std::vector<std::string> keys;
  if (table_ == nullptr) return keys;
  for (const auto& [k, v] : *table_) keys.emplace_back(k.str());
  return keys;
}

void Section::Finish() const {
  if (table_ == nullptr) return;
  for (const auto& [k, v] : *table_) {
    const std::string key(k.str());
    if (std::find(read_.begin(), read_.end(), key) == read_.end()) {
      throw ConfigError(*file_, LineOf(v, line_), KeyPath(key), "unknown key (see docs/configuration.md for the schema)");
    }
  }
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, 0, "", "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

toml::table ParseToml(const std::string& text, const std::string& source_name) {
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw ConfigError(source_name, static_cast<int>(e.source().begin.line), "", std::string("TOML syntax error: ") + std::string(e.description()));
  }
}

/// The sub-table `key` of `parent`, created if absent. @throws ConfigError if it is not a table.
toml::table& SubTable(toml::table& parent, const std::string& key, const std::string& file, const std::string& key_path) {
  if (!parent.contains(key)) parent.insert(key, toml::table{});
  toml::table* t = parent.get(key)->as_table();
  if (t == nullptr) throw ConfigError(file, static_cast<int>(parent.get(key)->source().begin.line), key_path, "expected a table");
  return *t;
}

toml::array& SubArray(toml::table& parent, const std::string& key, const std::string& file, const std::string& key_path) {
  if (!parent.contains(key)) parent.insert(key, toml::array{});
  toml::array* a = parent.get(key)->as_array();
  if (a == nullptr) throw ConfigError(file, static_cast<int>(parent.get(key)->source().begin.line), key_path, "expected an array of tables");
  return *a;
}

toml::array NumberArray(const std::vector<double>& values) {
  toml::array a;
  for (double v : values) a.push_back(v);
  return a;
}

double NumberOr(const toml::node* node, double fallback) {
  if (node == nullptr) return fallback;
  if (node->is_integer()) return static_cast<double>(*node->value<int64_t>());
  return node->value<double>().value_or(fallback);
}


}  // namespace rotorlab::config::detail
