// Plugin shell of LmnLaw for the CE-150: parameters in, ABI calls through; `rotorlab design --json`
// prints every local model's plant, weights, generalized plant, controller and γ.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lmn_law.hpp"
#include "rotorlab/common/json.hpp"
#include "rotorlab/control/validity.hpp"
#include "rotorlab/two_axis_controller.hpp"

namespace {

using rotorlab::plugin::ParamSet;
using rotorlab::laws::LmnConfig;
using rotorlab::laws::LmnLaw;

constexpr rl_param_schema kSchema[] = {
    {"operating_points", RL_PARAM_NUMBERS, "rad", 0, 1.9, 0, nullptr, nullptr, "the local models' elevations psi*; default 0, 5pi/16, 9pi/16"},
    {"e_ss", RL_PARAM_NUMBERS, "", 1e-9, 1, 0, nullptr, nullptr, "W_S steady-state error bound per model and output (psi, phi, psi, phi, ...)"},
    {"omega_b", RL_PARAM_NUMBERS, "rad/s", 1e-9, 1e3, 0, nullptr, nullptr, "W_S bandwidth per model and output"},
    {"m_p", RL_PARAM_NUMBERS, "", 1e-3, 1e3, 0, nullptr, nullptr, "W_S peak sensitivity bound per model and output"},
    {"w_t", RL_PARAM_NUMBERS, "", 1e-9, 1e3, 0, nullptr, nullptr, "constant W_T per model and output"},
    {"eps_u", RL_PARAM_NUMBER, "", 1e-9, 1, 1e-3, nullptr, nullptr, "W_KS = eps_u I (D18)"},
    {"delta", RL_PARAM_NUMBER, "", 1e-9, 1, 1e-3, nullptr, nullptr, "input disturbance weight (D18)"},
    {"rolloff", RL_PARAM_NUMBER, "", 0, 1e6, 1000, nullptr, nullptr, "W_S made strictly proper with a pole at rolloff * omega_b; 0 = exact W_S"},
    {"gamma_factor", RL_PARAM_NUMBER, "", 1, 10, 1.1, nullptr, nullptr, "design gamma = gamma_factor * gamma_opt"},
    {"gain_compensation", RL_PARAM_BOOL, "", 0, 0, 1, nullptr, nullptr, "prefilter N_i = T_i(0)^-1 on the reference deviation (D19)"},
    {"anti_windup", RL_PARAM_BOOL, "", 0, 0, 1, nullptr, nullptr, "observer-form anti-windup toward the applied input"},
    {"inertia_mode", RL_PARAM_STRING, "", 0, 0, 0, "literal", "literal|reciprocal", "the model's reading of I, I_phi (D11); must match [ce150]"},
    {"gyro_sign", RL_PARAM_NUMBER, "", -1, 1, 1, nullptr, nullptr, "the model's gyroscopic sign (D12); must match [ce150]"},
};

class LmnPlugin final : public rotorlab::plugin::TwoAxisController<LmnLaw, LmnConfig> {
 public:
  using TwoAxisController::TwoAxisController;

  // "design": every local model's synthesis; "validity": the validity functions Φ_i(ψ) sampled over
  // the elevation, as the law blends with them (docs/cli.md, `rotorlab design --report validity`).
  std::string Describe(const std::string& what) const override {
    if (what == "design") return law_->design().Json();
    if (what != "validity") return "";
    const std::vector<double>& points = law_->config().operating_points;
    std::vector<double> elevation;
    std::vector<std::vector<double>> phi(points.size());
    std::vector<double> at(points.size());
    for (int k = 0; k <= 200; ++k) {
      const double psi = -0.5 + 2.5 * k / 200.0;  // [-0.5, 2.0] rad: hanging to beyond the last point
      elevation.push_back(psi);
      rotorlab::control::TrapezoidalValidity(points, psi, at);
      for (size_t i = 0; i < points.size(); ++i) phi[i].push_back(at[i]);
    }
    rotorlab::json::Writer w;
    w.BeginObject().Key("validity").BeginObject().Key("operating_points").Numbers(points).Key("elevation_rad").Numbers(elevation).Key("phi").BeginArray();
    for (const auto& row : phi) w.Numbers(row);
    w.EndArray().EndObject().EndObject();
    return w.str();
  }

 private:
  LmnConfig ReadConfig(ParamSet& p) const override {
    LmnConfig c = LmnConfig::Thesis();
    c.operating_points = p.Numbers("operating_points", c.operating_points, 0);
    const size_t n = c.operating_points.size();
    if (n > static_cast<size_t>(LmnLaw::kMaxModels)) throw rotorlab::plugin::ParamError("parameter 'operating_points': at most 4");
    // The weights: the thesis' Table 4.4 for its three points; otherwise they must be given.
    auto flat = [&](auto member) {
      std::vector<double> v;
      for (const auto& w : c.weights) v.insert(v.end(), (w.*member).begin(), (w.*member).end());
      return v;
    };
    const bool thesis_points = c.operating_points == LmnConfig::Thesis().operating_points;
    auto read = [&](const char* key, auto member) {  // ranges: the schema
      const std::vector<double> fallback = thesis_points ? flat(member) : std::vector<double>{};
      const std::vector<double> v = p.Numbers(key, fallback, 2 * n);
      if (v.size() != 2 * n) throw rotorlab::plugin::ParamError(std::string("parameter '") + key + "': 2 values per operating point expected");
      return v;
    };
    const auto e_ss = read("e_ss", &rotorlab::laws::LmnLocalWeights::e_ss);
    const auto omega_b = read("omega_b", &rotorlab::laws::LmnLocalWeights::omega_b);
    const auto m_p = read("m_p", &rotorlab::laws::LmnLocalWeights::m_p);
    const auto w_t = read("w_t", &rotorlab::laws::LmnLocalWeights::w_t);
    c.weights.assign(n, {});
    for (size_t i = 0; i < n; ++i) {
      c.weights[i].e_ss = {e_ss[2 * i], e_ss[2 * i + 1]};
      c.weights[i].omega_b = {omega_b[2 * i], omega_b[2 * i + 1]};
      c.weights[i].m_p = {m_p[2 * i], m_p[2 * i + 1]};
      c.weights[i].w_t = {w_t[2 * i], w_t[2 * i + 1]};
    }
    c.eps_u = p.Number("eps_u");
    c.delta = p.Number("delta");
    c.rolloff = p.Number("rolloff");
    c.gamma_factor = p.Number("gamma_factor");
    c.gain_compensation = p.Bool("gain_compensation");
    c.anti_windup = p.Bool("anti_windup");
    c.plant.reciprocal_inertia = p.String("inertia_mode") == "reciprocal";
    c.plant.gyro_sign = p.Number("gyro_sign");
    if (c.plant.gyro_sign != 1.0 && c.plant.gyro_sign != -1.0) throw rotorlab::plugin::ParamError("parameter 'gyro_sign': expected +1 or -1");
    c.sample_time_s = rig().period_s;
    for (size_t i = 0; i < 2; ++i) {
      c.u_min[i] = rig().u_min[i];
      c.u_max[i] = rig().u_max[i];
    }
    return c;  // LmnLaw's constructor synthesizes; a failure throws and is reported
  }
};

}  // namespace

ROTORLAB_EXPORT_CONTROLLER(LmnPlugin, "lmn_hinf", "1.0.0", 2, 2, 2, kSchema)
