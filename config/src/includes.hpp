#pragma once
// A deployment's `include = ["FILE", ...]` (docs/configuration.md): files that set plant
// parameters, such as the [<plant>.nominal] table `rotorlab identify --out` writes. Each is read
// relative to the deployment's directory and may hold only the deployment's plant's `nominal` and
// `scale` tables; their keys join the deployment's, and a key set in two places is refused. Internal
// to rotorlab::config.

#include <toml++/toml.h>

#include <string>

namespace rotorlab::config::detail {

/// Merges the included files into `root` and removes its `include` key; returns their bytes in
/// order (they belong in the deployment's hash). @throws ConfigError naming the file and key.
std::string MergeIncludes(toml::table& root, const std::string& deployment_path);

}  // namespace rotorlab::config::detail
