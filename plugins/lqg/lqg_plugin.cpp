// Plugin shell of LqgLaw: parameters in, synthesis at configure time, ABI calls through.
#include <cmath>
#include <memory>
#include <optional>
#include <utility>

#include "lqg_law.hpp"
#include "rotorlab/two_axis_controller.hpp"

namespace {

using rotorlab::plugin::ParamSet;
using rotorlab::laws::LqgConfig;
using rotorlab::laws::LqgLaw;

constexpr rl_param_schema kSchema[] = {
    {"model", RL_PARAM_STRING, "", 0, 0, 0, "TB", "TB|TA", "the TRMS model the controller is designed on and predicts with"},
    {"nominal", RL_PARAM_STRING, "", 0, 0, 0, "trim", "trim|thesis_zero", "nominal (x°, u°): the hover trim of the reference, or (0, 0) as printed"},
    {"jacobian", RL_PARAM_STRING, "", 0, 0, 0, "block_diagonal", "block_diagonal|full", "the thesis' decoupled Jacobian, or the full one"},
    {"integral", RL_PARAM_BOOL, "", 0, 0, 0, nullptr, nullptr, "integral action on az and el"},
    {"design_elevation", RL_PARAM_NUMBER, "rad", -1.2, 1.2, 0.0, nullptr, nullptr, "the design point: trim(el = this)"},
    {"q", RL_PARAM_NUMBERS, "", 0, 1e9, 0, nullptr, nullptr, "diag(Q) over the states (T-B 6, T-A 7); default 100, 5, 1, ..."},
    {"r", RL_PARAM_NUMBERS, "", 1e-9, 1e9, 1, nullptr, nullptr, "diag(R) over [main, tail]"},
    {"w", RL_PARAM_NUMBERS, "", 0, 1e9, 1, nullptr, nullptr, "diag(W), process noise on every state"},
    {"n", RL_PARAM_NUMBERS, "", 1e-9, 1e9, 1, nullptr, nullptr, "diag(N), measurement noise on [az, el]"},
    {"q_integral", RL_PARAM_NUMBERS, "", 0, 1e9, 10, nullptr, nullptr, "diag(Q) of the two integrators"},
    {"k_c", RL_PARAM_NUMBER, "", -10, 10, -0.2, nullptr, nullptr, "T-A: the tail's reaction coefficient the design model has (match [trms.nominal] k_c)"},
    {"printed_main_polynomial", RL_PARAM_BOOL, "", 0, 0, 0, nullptr, nullptr, "T-B: the thesis' printed omega_m"},
    {rotorlab::plugin::kPlantParametersKey, RL_PARAM_STRING, "", 0, 0, 0, "", nullptr,
     "set by rotorlab: the rig's plant parameters; a T-B design model takes them (identified values reach the design)"},
};

class LqgPlugin final : public rotorlab::plugin::TwoAxisController<LqgLaw, LqgConfig> {
 public:
  using TwoAxisController::TwoAxisController;

  std::string Describe(const std::string& what) const override { return what == "design" ? law_->design().Json() : ""; }

 private:
  LqgConfig ReadConfig(ParamSet& p) const override {
    LqgConfig c;
    c.model = p.String("model") == "TA" ? rotorlab::laws::TrmsModel::kTA : rotorlab::laws::TrmsModel::kTB;  // the schema allows only these two
    c.nominal = p.String("nominal") == "thesis_zero" ? rotorlab::laws::LqgNominal::kThesisZero : rotorlab::laws::LqgNominal::kTrim;
    c.full_jacobian = p.String("jacobian", c.model == rotorlab::laws::TrmsModel::kTA ? "full" : "block_diagonal") == "full";
    c.integral = p.Bool("integral");
    c.design_elevation_rad = p.Number("design_elevation");
    const size_t n = c.model == rotorlab::laws::TrmsModel::kTA ? 7 : 6;
    std::vector<double> q_default(n, 1.0);
    q_default[0] = 100.0;  // D8: the weight 100 is on the azimuth, as printed
    q_default[1] = 5.0;
    c.q = p.Numbers("q", q_default, n);
    c.r = p.Numbers("r", {1.0, 1.0}, 2);
    c.w = p.Numbers("w", std::vector<double>(n, 1.0), n);
    c.n = p.Numbers("n", {1.0, 1.0}, 2);
    c.q_integral = p.Numbers("q_integral", {10.0, 10.0}, 2);
    c.printed_main_polynomial = p.Bool("printed_main_polynomial");
    c.ta_k_c = p.Number("k_c");
    // A T-B design on a T-B rig is designed on the rig's own values ([trms.nominal], include).
    std::vector<rotorlab::plugin::NamedValue> values;
    for (const auto& ref : rotorlab::plants::trms::ParameterRefs(c.tb)) values.push_back({ref.name.data(), ref.value});
    (void)rotorlab::plugin::ApplyPlantParameters(p.Text(rotorlab::plugin::kPlantParametersKey), "trms",
                                                 c.model == rotorlab::laws::TrmsModel::kTA ? "TA" : "TB", values);
    c.input_limit = std::min(std::abs(rig().u_min[0]), std::abs(rig().u_max[0]));
    return c;  // LqgLaw's constructor synthesizes; a failed synthesis throws and is reported
  }
};

}  // namespace

ROTORLAB_EXPORT_CONTROLLER(LqgPlugin, "lqg", "1.0.0", 2, 2, 2, kSchema)
