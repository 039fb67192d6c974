#pragma once
// A campaign (`rotorlab campaign SPEC --out DIR`, docs/campaigns.md): one scenario run many times,
// each run with its own draw of factors on plant parameters, the sensor noise and controller
// parameters, and its own noise seed, every run reproducible from (seed, index).
//
//   scenario = "fig3_2_lqg.toml"          # relative to the spec
//   runs = 200                            # per grid point
//   seed = 1
//   [vary."plant.k_v"]                    # a factor on the simulated rig's k_v ([plant.scale])
//   uniform = [0.8, 1.2]
//   [vary."noise.sigma"]                  # a factor on every sigma of the scenario's [noise]
//   normal = [1.0, 0.1]
//   [grid."controller.delta"]             # a factor on a controller parameter, swept
//   values = [0.5, 1.0, 2.0]
//
// Not realtime-safe (configuration time). Every function here is pure but for LoadCampaign's read.

#include <cstdint>
#include <string>
#include <vector>

namespace rotorlab::config {

/// What a varied name acts on: "plant.NAME", "noise.sigma", "controller.NAME".
enum class VaryTarget : uint8_t { kPlant, kNoise, kController };
/// How a factor is drawn: uniform [lo, hi], normal [mean, sd], or a grid's listed values.
enum class VaryDistribution : uint8_t { kUniform, kNormal, kGrid };

struct Varied {
  std::string name;  ///< as in the spec: "plant.k_v"
  VaryTarget target = VaryTarget::kPlant;
  std::string key;   ///< the parameter: "k_v" (empty for noise.sigma)
  VaryDistribution distribution = VaryDistribution::kUniform;
  double a = 0.0, b = 0.0;     ///< uniform: lo, hi; normal: mean, sd
  std::vector<double> values;  ///< grid
  double base = 1.0;           ///< the value the factor multiplies (the scenario's, or the deployment's, or 1)
  int line = 0;
};

struct CampaignSpec {
  std::string path;           ///< the spec file
  std::string scenario_path;  ///< absolute
  std::string scenario_text;  ///< as read
  uint64_t runs = 0;          ///< per grid point
  uint64_t seed = 0;
  std::vector<Varied> vary;   ///< drawn per run, in the order of their names (as TOML keeps a table)
  std::vector<Varied> grid;   ///< swept: every combination, in name order (the last fastest)
};

/// @throws ConfigError naming the line and key (an unknown name, a parameter the scenario's
/// deployment does not have, a bad range, a missing [noise] for noise.sigma).
CampaignSpec LoadCampaign(const std::string& path);

/// runs × the grid's points.
[[nodiscard]] uint64_t CampaignRunCount(const CampaignSpec& spec);

/// One run of a campaign: its index (0-based), its noise seed and a factor per varied name (the
/// vary entries, then the grid entries).
struct RunDraw {
  uint64_t index = 0;
  uint64_t seed = 0;
  std::vector<double> factors;
};

/// Run `index`'s draw: a function of (spec.seed, index) alone, the same on every machine
/// (SplitMix64 and Box–Muller, no library distribution).
[[nodiscard]] RunDraw DrawRun(const CampaignSpec& spec, uint64_t index);

/// The scenario file of a run: the campaign's scenario with the draw applied ([plant.scale],
/// [noise] sigma, [controller.params], experiment.seed) and its config path made absolute.
[[nodiscard]] std::string RunScenarioText(const CampaignSpec& spec, const RunDraw& draw);

}  // namespace rotorlab::config
