#pragma once
// The part every C++ controller plugin shares: a control law built from a Config that the plugin
// reads from its parameters (ReadConfig), and live parameters as a whole new law, prepared off the
// RT thread and swapped in at a cycle boundary, then activated bumplessly where the rig is.
// Realtime-safe: ApplyParams (a swap of the two laws: values, or moves of heap pointers). Configure
// and PrepareParams are configuration time.

#include <memory>
#include <optional>
#include <utility>

#include "rotorlab/plugin.hpp"

namespace rotorlab::plugin {

template <typename Law, typename Config>
class LawController : public Controller {
 public:
  using Controller::Controller;

  void Configure(ParamSet& p) final { law_.emplace(ReadConfig(p)); }
  std::unique_ptr<ParamBlock> PrepareParams(ParamSet& p) final { return std::make_unique<Block>(ReadConfig(p)); }
  void ApplyParams(ParamBlock& block, const rl_seed& seed) noexcept final {
    std::swap(*law_, static_cast<Block&>(block).law);
    (void)Activate(seed);  // the new law starts where the rig is
  }

 protected:
  /// The law's configuration from the plugin's parameters. @throws ParamError (and whatever the
  /// law's constructor throws, e.g. a failed synthesis) — configuration time.
  virtual Config ReadConfig(ParamSet& p) const = 0;

  std::optional<Law> law_;  // built in Configure (non-RT)

 private:
  struct Block final : ParamBlock {
    explicit Block(const Config& c) : law(c) {}
    Law law;
  };
};

}  // namespace rotorlab::plugin
