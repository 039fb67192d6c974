#include "includes.hpp"

#include <filesystem>

#include "rotorlab/config/error.hpp"
#include "section.hpp"

namespace rotorlab::config::detail {

std::string MergeIncludes(toml::table& root, const std::string& deployment_path) {
  const toml::node* node = root.get("include");
  if (node == nullptr) return "";
  const int line = static_cast<int>(node->source().begin.line);
  const toml::array* files = node->as_array();
  if (files == nullptr) throw ConfigError(deployment_path, line, "include", "expected an array of file names, e.g. include = [\"identified.toml\"]");
  const std::string plant = root["rig"]["plant"].value_or(std::string("trms"));
  const std::filesystem::path dir = std::filesystem::path(deployment_path).parent_path();
  std::string bytes;
  for (const toml::node& entry : *files) {
    const auto name = entry.value<std::string>();
    if (!name || name->empty()) throw ConfigError(deployment_path, line, "include", "expected file names (strings)");
    const std::string path = std::filesystem::path(*name).is_absolute() ? *name : (dir / *name).string();
    std::string text;
    try {
      text = ReadText(path);
    } catch (const std::exception&) {
      throw ConfigError(deployment_path, line, "include", "cannot read " + path);
    }
    bytes += text;
    const toml::table included = ParseToml(text, path);
    for (const auto& [key, value] : included) {
      const auto* plant_table = value.as_table();
      if (key.str() != plant || plant_table == nullptr) {
        throw ConfigError(path, static_cast<int>(value.source().begin.line), std::string(key.str()),
                          "an included file sets only the plant's parameters: [" + plant + ".nominal] and [" + plant + ".scale]");
      }
      for (const auto& [sub, table] : *plant_table) {
        if ((sub.str() != "nominal" && sub.str() != "scale") || !table.is_table()) {
          throw ConfigError(path, static_cast<int>(table.source().begin.line), plant + "." + std::string(sub.str()),
                            "an included file sets only [" + plant + ".nominal] and [" + plant + ".scale]");
        }
        if (!root.contains(plant)) root.insert(plant, toml::table{});
        toml::table* target_plant = root.get_as<toml::table>(plant);
        if (target_plant == nullptr) throw ConfigError(deployment_path, 1, plant, "expected a table");
        if (!target_plant->contains(sub.str())) target_plant->insert(sub.str(), toml::table{});
        toml::table* target = target_plant->get_as<toml::table>(sub.str());
        for (const auto& [name_key, v] : *table.as_table()) {
          if (target->contains(name_key.str())) {
            throw ConfigError(path, static_cast<int>(v.source().begin.line), plant + "." + std::string(sub.str()) + "." + std::string(name_key.str()),
                              "also set in " + deployment_path + " (or an earlier include): set it in one place");
          }
          target->insert(name_key.str(), v);
        }
      }
    }
  }
  root.erase("include");
  return bytes;
}

}  // namespace rotorlab::config::detail
