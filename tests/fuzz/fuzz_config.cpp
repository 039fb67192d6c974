// Fuzz the deployment and scenario loaders: any text is either a deployment (or scenario) or a
// ConfigError naming file, line and key. Anything else escaping (another exception, a crash, a
// sanitizer report) is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/config/error.hpp"
#include "rotorlab/config/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto d = rotorlab::config::ParseDeployment(text, "fuzz.toml");
    if (d.rig.name.empty()) std::abort();  // a deployment always names its rig
  } catch (const rotorlab::config::ConfigError& e) {
    if (e.line() < 0) std::abort();
  }
  try {
    (void)rotorlab::config::ParseScenario(text, "fuzz-scenario.toml");
  } catch (const rotorlab::config::ConfigError&) {
  }
  return 0;
}
