#pragma once
// Typed, checked access to one TOML table; remembers which keys were read so that Finish() can
// refuse any key the schema does not know. Internal to rotorlab::config.

#include <toml++/toml.h>

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "rotorlab/common/setting.hpp"
#include "rotorlab/config/error.hpp"

namespace rotorlab::config::detail {

class Section {
 public:
  Section(const toml::table* table, std::string path, const std::string* file, int line);

  [[nodiscard]] bool present() const noexcept { return table_ != nullptr; }
  [[nodiscard]] bool has(const std::string& key) const;
  [[nodiscard]] bool is_array(const std::string& key) const;
  [[nodiscard]] int line() const noexcept { return line_; }
  [[nodiscard]] std::string KeyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  double Number(const std::string& key, std::optional<double> fallback, double min, double max, const char* unit);
  int Integer(const std::string& key, std::optional<int> fallback, int min, int max);
  bool Bool(const std::string& key, std::optional<bool> fallback);
  std::string String(const std::string& key, std::optional<std::string> fallback, const std::vector<std::string>& choices = {});
  std::string Identifier(const std::string& key, std::optional<std::string> fallback);
  std::vector<double> Numbers(const std::string& key, std::optional<std::vector<double>> fallback, size_t min_len, size_t max_len);
  /// An array of non-empty strings, at most max_len of them.
  std::vector<std::string> Strings(const std::string& key, std::optional<std::vector<std::string>> fallback, size_t max_len);
  Section Table(const std::string& key);
  /// An array of tables ([[a.b]]); empty if absent.
  std::vector<Section> TableArray(const std::string& key);
  /// Every key of this table (but `skip`) as an untyped Setting (numbers, booleans, strings, number arrays).
  std::vector<Setting> Settings(const std::vector<std::string>& skip = {});
  /// Iterate a table whose keys are user-chosen names (e.g. [controllers.*]).
  [[nodiscard]] std::vector<std::string> Keys() const;
  const toml::node* Raw(const std::string& key);

  /// @throws ConfigError for the first key that was never read.
  void Finish() const;

  [[noreturn]] void Fail(const std::string& key, const std::string& message) const;
  [[noreturn]] void FailAt(const toml::node& node, const std::string& key, const std::string& message) const;

 private:
  const toml::node* Lookup(const std::string& key);
  const toml::table* table_;
  std::string path_;
  const std::string* file_;
  int line_;
  std::vector<std::string> read_;
};

/// Human name of a TOML value's type and its text, for "got …" in messages.
std::string Describe(const toml::node& node);

/// A whole file's text. @throws ConfigError "cannot open the file".
std::string ReadText(const std::string& path);
/// TOML text parsed. @throws ConfigError naming `source_name` and the line of the syntax error.
toml::table ParseToml(const std::string& text, const std::string& source_name);

/// Editing a parsed file (a derived deployment, a campaign's run scenario):
/// the sub-table `key` of `parent`, created if absent. @throws ConfigError if it is not a table.
toml::table& SubTable(toml::table& parent, const std::string& key, const std::string& file, const std::string& key_path);
/// The array of tables `key` of `parent`, created if absent. @throws ConfigError if it is not one.
toml::array& SubArray(toml::table& parent, const std::string& key, const std::string& file, const std::string& key_path);
toml::array NumberArray(const std::vector<double>& values);
/// A number (integer or float) node's value; `fallback` if absent or not a number.
double NumberOr(const toml::node* node, double fallback);

}  // namespace rotorlab::config::detail
