// Plugin shell of QuadPidLaw (thesis ch. 6): gains and vehicle constants in, rotor speeds out.
#include <cmath>
#include <memory>
#include <optional>
#include <utility>

#include "quad_pid_law.hpp"
#include "rotorlab/common/json.hpp"
#include "rotorlab/law_controller.hpp"

namespace {

using rotorlab::plugin::ParamSet;
using rotorlab::laws::QuadPidConfig;
using rotorlab::laws::QuadPidLaw;

constexpr rl_param_schema kSchema[] = {
    {"kp", RL_PARAM_NUMBERS, "", 0, 1e4, 0, nullptr, nullptr, "proportional gains for [z, roll, pitch, yaw]; thesis 5, 3, 3, 3"},
    {"ki", RL_PARAM_NUMBERS, "", 0, 1e4, 0, nullptr, nullptr, "integral gains; thesis 0.3, 0.5, 0.5, 0.5"},
    {"kd", RL_PARAM_NUMBERS, "", 0, 1e4, 0, nullptr, nullptr, "derivative gains; thesis 0.5, 1.5, 1.5, 1.5"},
    {"integrate_below", RL_PARAM_NUMBERS, "m, rad", 0, 100, 0.3, nullptr, nullptr, "conditional integration thresholds"},
    {"derivative_tau", RL_PARAM_NUMBER, "s", 0, 1, 0.01, nullptr, nullptr, "derivative low-pass time constant"},
    {"filter", RL_PARAM_NUMBERS, "s", 0, 10, 0, nullptr, nullptr, "measurement low-pass time constants for [z, roll, pitch, yaw] (0: none, the thesis' law)"},
    {"mass", RL_PARAM_NUMBER, "kg", 0.01, 100, 0.68, nullptr, nullptr, "vehicle mass for the gravity feedforward"},
    {rotorlab::plugin::kPlantParametersKey, RL_PARAM_STRING, "", 0, 0, 0, "", nullptr,
     "set by rotorlab: the rig's plant parameters; the mixing and the hover feedforward take b, d, l and g from them (identified values reach the law)"},
};

class QuadPidPlugin final : public rotorlab::plugin::LawController<QuadPidLaw, QuadPidConfig> {
 public:
  using LawController::LawController;

  std::string Describe(const std::string& what) const override {
    if (what != "design") return "";
    const auto& c = law_->config();
    rotorlab::json::Writer w;
    w.BeginObject().Key("axes").BeginArray().String("z").String("roll").String("pitch").String("yaw").EndArray();
    w.Key("gains").BeginObject().Key("kp").Numbers(c.kp).Key("ki").Numbers(c.ki).Key("kd").Numbers(c.kd).EndObject();
    w.Key("integrate_below").Numbers(c.integrate_below).Key("derivative_tau_s").Number(c.derivative_tau_s).Key("filter_s").Numbers(c.filter_s);
    w.Key("limits").BeginObject().Key("rotor_speed_min").Number(0.0).Key("rotor_speed_max").Number(c.vehicle.max_speed_radps).EndObject();
    w.Key("vehicle").BeginObject().Key("mass_kg").Number(c.vehicle.mass_kg).Key("b").Number(c.vehicle.thrust_coeff).Key("d").Number(c.vehicle.drag_coeff);
    w.Key("l_m").Number(c.vehicle.arm_m).Key("g").Number(c.vehicle.gravity_mps2).EndObject();
    w.Key("hover_speed_radps").Number(rotorlab::plants::quadrotor::HoverSpeed(c.vehicle)).EndObject();
    return w.str();
  }
  rl_status Activate(const rl_seed& seed) noexcept override {
    law_->Activate(Outputs(seed.y), Outputs(seed.r), {seed.u_last[0], seed.u_last[1], seed.u_last[2], seed.u_last[3]});
    return RL_OK;
  }
  rl_status Update(const rl_update_in& in, rl_update_out& out) noexcept override {
    const auto u = law_->Update(Outputs(in.y), Outputs(in.r), in.dt_s);
    bool finite = true;
    for (size_t i = 0; i < 4; ++i) {
      out.u[i] = u[i];
      finite = finite && std::isfinite(u[i]);
    }
    return finite ? RL_OK : RL_ERR_NUMERIC;
  }

 private:
  static QuadPidLaw::Outputs Outputs(const double* v) noexcept { return {v[0], v[1], v[2], v[3], v[4], v[5]}; }
  QuadPidConfig ReadConfig(ParamSet& p) const override {
    QuadPidConfig c;
    p.Numbers("kp", c.kp);  // four each; ranges from the schema
    p.Numbers("ki", c.ki);
    p.Numbers("kd", c.kd);
    p.Numbers("integrate_below", c.integrate_below);
    p.Numbers("filter", c.filter_s);
    c.derivative_tau_s = p.Number("derivative_tau");
    c.vehicle.mass_kg = p.Number("mass");
    // The rig's thrust and drag factors, arm and gravity ([quadrotor.nominal], include: a stand's
    // identified b and d); the mass stays this controller's own `mass` (a payload is a tuning choice).
    const rotorlab::plugin::NamedValue vehicle[] = {{"b", &c.vehicle.thrust_coeff}, {"d", &c.vehicle.drag_coeff}, {"l", &c.vehicle.arm_m},
                                                    {"g", &c.vehicle.gravity_mps2}};
    (void)rotorlab::plugin::ApplyPlantParameters(p.Text(rotorlab::plugin::kPlantParametersKey), "quadrotor", "flight", vehicle);
    c.vehicle.max_speed_radps = rig().u_max[0];  // the rig's rotor-speed limit
    return c;
  }
};

}  // namespace

ROTORLAB_EXPORT_CONTROLLER(QuadPidPlugin, "quad_pid", "1.0.0", 6, 6, 4, kSchema)
