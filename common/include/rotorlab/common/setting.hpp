#pragma once
// A key = value setting read from a deployment file, with the line it came from, for modules that
// interpret settings the config loader cannot know (controller parameters, plant options). They
// report a bad setting with SettingError; the caller adds the file name. Configuration time only.

#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace rotorlab {

struct Setting {
  std::string key;
  std::variant<double, bool, std::string, std::vector<double>> value;
  int line = 0;  ///< 1-based line in the source file; 0 if not from a file
};

/// A setting that was refused: names the key (as written in its table) and what was expected.
class SettingError : public std::invalid_argument {
 public:
  SettingError(std::string key, int line, const std::string& message)
      : std::invalid_argument(message), key_(std::move(key)), line_(line) {}
  [[nodiscard]] const std::string& key() const noexcept { return key_; }
  [[nodiscard]] int line() const noexcept { return line_; }

 private:
  std::string key_;
  int line_;
};

/// The plant table of a deployment ([trms], [ce150] or [quadrotor]): options, nominal-value
/// overrides ([<plant>.nominal]) and uncertainty scales ([<plant>.scale]) by parameter name.
struct PlantSettings {
  std::string table;  ///< the table's name, for messages ("trms")
  std::vector<Setting> options;
  std::vector<Setting> nominal;
  std::vector<Setting> scale;
};

}  // namespace rotorlab
