#pragma once
// `rotorlab controller new`: the files of an out-of-tree controller project (docs/sdk.md), built
// against the installed SDK alone. Pure: names and contents; the CLI writes them.

#include <string>
#include <vector>

namespace rotorlab::tools {

enum class ScaffoldLanguage : uint8_t { kCpp, kC };

struct ScaffoldFile {
  std::string path;  ///< relative to the project directory
  std::string content;
};

/// @throws std::invalid_argument for a name not of [a-z][a-z0-9_]* (≤ 40) or an unknown plant.
std::vector<ScaffoldFile> Scaffold(const std::string& name, ScaffoldLanguage language, const std::string& plant);

}  // namespace rotorlab::tools
