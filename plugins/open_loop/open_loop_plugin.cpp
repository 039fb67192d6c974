// Plugin shell of InputSchedule: the plant's inputs follow a schedule of steps, open loop (thesis
// §2.2, §2.4; experiments/fig2_*). Any plant: its dimensions are the rig's. Realtime-safe where the
// ABI says (Update: a lookup and a copy).
#include <cstdio>
#include <string>

#include "input_schedule.hpp"
#include "rotorlab/common/json.hpp"
#include "rotorlab/law_controller.hpp"

namespace {

using rotorlab::laws::InputSchedule;
using rotorlab::laws::InputScheduleConfig;
using rotorlab::plugin::ParamError;
using rotorlab::plugin::ParamSet;

constexpr rl_param_schema kSchema[] = {
    {"times", RL_PARAM_NUMBERS, "s", 0, 1e9, 0, nullptr, nullptr, "step times, increasing, from the executive's start; default [0]"},
    {"inputs", RL_PARAM_NUMBERS, "input units", -1e9, 1e9, 0, nullptr, nullptr,
     "one row of the rig's inputs per step, row after row, within the rig's limits; default all zero"},
};

class OpenLoopPlugin final : public rotorlab::plugin::LawController<InputSchedule, InputScheduleConfig> {
 public:
  using LawController::LawController;

  std::string Describe(const std::string& what) const override {
    if (what != "design") return "";
    const auto& c = law_->config();
    rotorlab::json::Writer w;
    w.BeginObject().Key("times_s").Numbers(c.times_s).Key("inputs").Numbers(c.inputs).Key("n_inputs").Number(static_cast<double>(c.n_inputs)).EndObject();
    return w.str();
  }
  // Open loop has no state to seed: the schedule is a function of time.
  rl_status Activate(const rl_seed& /*seed*/) noexcept override { return RL_OK; }
  rl_status Update(const rl_update_in& in, rl_update_out& out) noexcept override {
    const auto u = law_->At(in.t_s);
    for (size_t i = 0; i < u.size(); ++i) out.u[i] = u[i];
    return RL_OK;
  }

 private:
  InputScheduleConfig ReadConfig(ParamSet& p) const override {
    InputScheduleConfig c;
    c.n_inputs = rig().n_u;
    c.times_s = p.Numbers("times", {0.0}, 0);
    c.inputs = p.Numbers("inputs", std::vector<double>(c.times_s.size() * c.n_inputs, 0.0), 0);
    try {
      (void)InputSchedule(c);  // its shape: refused as a parameter error, not an internal one
    } catch (const std::invalid_argument& e) {
      throw ParamError(e.what());
    }
    for (size_t k = 0; k < c.inputs.size(); ++k) {
      const size_t i = k % c.n_inputs;
      if (c.inputs[k] < rig().u_min[i] || c.inputs[k] > rig().u_max[i]) {
        char text[160];
        std::snprintf(text, sizeof text, "parameter 'inputs': %g (step %zu, input %zu) is outside the rig's limits [%g, %g]", c.inputs[k], k / c.n_inputs, i,
                      rig().u_min[i], rig().u_max[i]);
        throw ParamError(text);
      }
    }
    return c;
  }
};

}  // namespace

ROTORLAB_EXPORT_CONTROLLER(OpenLoopPlugin, "open_loop", "1.0.0", 0, 0, 0, kSchema)
