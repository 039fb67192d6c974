#pragma once
// The [[excitation]] tables, the same in a deployment and in a scenario (which copies its own into
// the deployment it derives). Internal to rotorlab::config.

#include <toml++/toml.h>

#include <string>
#include <vector>

#include "rotorlab/config/deployment.hpp"
#include "section.hpp"

namespace rotorlab::config::detail {

/// Every [[excitation]] entry of `top`, each key checked (not yet against a rate or a plant).
std::vector<ExcitationConfig> ReadExcitationEntries(Section& top);
/// What the signals cannot be at this rate, and overlaps on one input. @throws ConfigError.
void CheckExcitationAtRate(const std::vector<ExcitationConfig>& entries, double rate_hz, const std::string& path);
/// An entry as the table it was read from (for a derived deployment).
toml::table ExcitationTable(const ExcitationConfig& e);

}  // namespace rotorlab::config::detail
