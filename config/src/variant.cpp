#include "rotorlab/config/variant.hpp"

#include <fstream>
#include <sstream>

#include "rotorlab/config/error.hpp"
#include "includes.hpp"
#include "section.hpp"

namespace rotorlab::config {
namespace {

// Merge `from` into `into`: tables recursively, arrays (of tables) extended, values replaced.
void Merge(toml::table& into, const toml::table& from) {
  for (const auto& [key, node] : from) {
    toml::node* mine = into.get(key);
    if (mine != nullptr && mine->is_table() && node.is_table()) {
      Merge(*mine->as_table(), *node.as_table());
    } else if (mine != nullptr && mine->is_array() && node.is_array()) {
      for (const auto& element : *node.as_array()) mine->as_array()->push_back(element);
    } else {
      into.insert_or_assign(key, node);
    }
  }
}

}  // namespace

std::string DeploymentVariant(const std::string& source_path, const std::vector<KeyEdit>& edits, const std::string& append) {
  toml::table root = detail::ParseToml(detail::ReadText(source_path), source_path);
  (void)detail::MergeIncludes(root, source_path);  // the variant lives elsewhere: it carries their values
  for (const auto& [dotted, value] : edits) {
    toml::table* table = &root;
    std::string rest = dotted;
    for (size_t dot; (dot = rest.find('.')) != std::string::npos; rest = rest.substr(dot + 1)) {
      const std::string part = rest.substr(0, dot);
      if (!table->contains(part)) table->insert(part, toml::table{});
      toml::node* next = table->get(part);
      if (!next->is_table()) throw ConfigError(source_path, 0, dotted, "'" + part + "' is not a table");
      table = next->as_table();
    }
    toml::table holder = detail::ParseToml("v = " + value, "the value of " + dotted);
    table->insert_or_assign(rest, *holder.get("v"));
  }
  if (!append.empty()) Merge(root, detail::ParseToml(append, "the appended TOML"));
  std::ostringstream out;
  out << root << "\n";
  return out.str();
}

std::string WriteDeploymentVariant(const std::string& source_path, const std::string& dest_path, const std::vector<KeyEdit>& edits, const std::string& append) {
  const std::string text = DeploymentVariant(source_path, edits, append);
  std::ofstream out(dest_path);
  if (!(out << text)) throw ConfigError(dest_path, 0, "", "cannot write the file");
  return dest_path;
}

}  // namespace rotorlab::config
