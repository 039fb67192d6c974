// Plugin shell of FlcLaw, built twice: flc_t1 (ROTORLAB_FLC_TYPE2 = 0) and flc_it2 (= 1).
// Parameters in, ABI calls through; `rotorlab design --surface` prints the control surface and
// `--report membership` the input MFs.
#include <algorithm>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "flc_law.hpp"
#include "rotorlab/common/json.hpp"
#include "rotorlab/two_axis_controller.hpp"

#ifndef ROTORLAB_FLC_TYPE2
#error "ROTORLAB_FLC_TYPE2 must be 0 or 1"
#endif

namespace {

using rotorlab::plugin::ParamSet;
using rotorlab::laws::FlcConfig;
using rotorlab::laws::FlcLaw;
constexpr bool kType2 = ROTORLAB_FLC_TYPE2 != 0;

// Table 5.1 in reading order: rows ė = PL, PS, Z, NS, NL; columns e = NL … PL; −2 = NL … 2 = PL.
std::vector<double> PrintedRules(const rotorlab::control::FuzzyRuleTable& t) {
  std::vector<double> out;
  for (int d = 4; d >= 0; --d) {
    for (size_t e = 0; e < 5; ++e) out.push_back(static_cast<double>(t[static_cast<size_t>(d)][e]) - 2.0);
  }
  return out;
}

constexpr rl_param_schema kCommon[] = {
    {"ke_el", RL_PARAM_NUMBER, "1/rad", 1e-6, 1e3, 0.5, nullptr, nullptr, "elevation error scaling K_e"},
    {"kd_el", RL_PARAM_NUMBER, "s/rad", 0, 1e3, 2.0, nullptr, nullptr, "elevation derivative scaling K_d"},
    {"ku_el", RL_PARAM_NUMBER, "drive units", -10, 10, 0.5, nullptr, nullptr, "elevation output scaling K_u"},
    {"ke_az", RL_PARAM_NUMBER, "1/rad", 1e-6, 1e3, 2.0, nullptr, nullptr, "azimuth error scaling K_e"},
    {"kd_az", RL_PARAM_NUMBER, "s/rad", 0, 1e3, 3.0, nullptr, nullptr, "azimuth derivative scaling K_d"},
    {"ku_az", RL_PARAM_NUMBER, "drive units", -10, 10, 1.0, nullptr, nullptr, "azimuth output scaling K_u"},
    {"centers", RL_PARAM_NUMBERS, "", -1, 1, 0, nullptr, nullptr, "the five MF centers NL..PL on [-1, 1]; default -1, -0.5, 0, 0.5, 1"},
    {"half_width", RL_PARAM_NUMBER, "", 0.01, 2, 0.5, nullptr, nullptr, "triangular MF half-width"},
    {"rules", RL_PARAM_NUMBERS, "", -2, 2, 0, nullptr, nullptr,
     "25 consequents (-2 = NL .. 2 = PL), rows de = PL..NL, columns e = NL..PL, as Table 5.1 prints; default Table 5.1"},
    {"derivative_tau", RL_PARAM_NUMBER, "s", 1e-4, 10, 0.02, nullptr, nullptr, "time constant of the error's filtered differentiator"},
    {"filter_el", RL_PARAM_NUMBER, "s", 0, 10, 0.02, nullptr, nullptr, "elevation measurement low-pass time constant (0: none)"},
    {"filter_az", RL_PARAM_NUMBER, "s", 0, 10, 0.05, nullptr, nullptr, "azimuth measurement low-pass time constant (0: none)"},
    {"output", RL_PARAM_STRING, "", 0, 0, 0, "absolute", "absolute|incremental", "PD-type (with trim feedforward) or PI-type u' = K_u Y"},
    {"trim_feedforward", RL_PARAM_BOOL, "", 0, 0, 1, nullptr, nullptr, "add the hover trim u_v*(r_el) to the main input (D21)"},
    {"bumpless_tau", RL_PARAM_NUMBER, "s", 1e-3, 100, 0.5, nullptr, nullptr, "decay of the start-up offset that makes activation bumpless"},
    {"printed_main_polynomial", RL_PARAM_BOOL, "", 0, 0, 0, nullptr, nullptr, "trim with the thesis' printed omega_m"},
#if ROTORLAB_FLC_TYPE2
    {"footprint", RL_PARAM_NUMBER, "", 0, 0.99, 0.2, nullptr, nullptr, "FOU delta: upper/lower MF half-widths 0.5(1 +/- delta)"},
    {"type_reduction", RL_PARAM_STRING, "", 0, 0, 0, "ekm", "ekm|km", "center-of-sets type reduction: Enhanced Karnik-Mendel or Karnik-Mendel"},
#endif
};

class FlcPlugin final : public rotorlab::plugin::TwoAxisController<FlcLaw, FlcConfig> {
 public:
  using TwoAxisController::TwoAxisController;

  std::string Describe(const std::string& what) const override {
    const FlcConfig& c = law_->config();
    rotorlab::json::Writer w;
    if (what == "surface") {
      // u[i][j]: the normalized output at de[i], e[j] (issue 7's interface).
      std::vector<double> grid;
      for (int k = -10; k <= 10; ++k) grid.push_back(k / 10.0);
      w.BeginObject().Key("surface").BeginObject().Key("e").Numbers(grid).Key("de").Numbers(grid).Key("u").BeginArray();
      for (double de : grid) {
        std::vector<double> row;
        for (double e : grid) row.push_back(law_->Surface(e, de));
        w.Numbers(row);
      }
      w.EndArray().EndObject().EndObject();
      return w.str();
    }
    if (what == "membership") {
      // lower[k][i], upper[k][i]: μ of term k (NL..PL) at x[i], as the law fuzzifies ê and ê̇ (for
      // type 1 the two are equal). `rotorlab design --report membership`, drawn by design_plots.py.
      std::vector<double> x;
      std::vector<std::vector<double>> lower(rotorlab::control::kFuzzyTerms), upper(rotorlab::control::kFuzzyTerms);
      std::array<double, rotorlab::control::kFuzzyTerms> lo{}, up{};
      for (int i = 0; i <= 400; ++i) {
        x.push_back(-1.0 + i / 200.0);
        law_->Memberships(x.back(), lo, up);
        for (size_t k = 0; k < lo.size(); ++k) {
          lower[k].push_back(lo[k]);
          upper[k].push_back(up[k]);
        }
      }
      w.BeginObject().Key("membership").BeginObject().Key("terms").BeginArray();
      for (const char* term : {"NL", "NS", "Z", "PS", "PL"}) w.String(term);
      w.EndArray().Key("x").Numbers(x).Key("lower").BeginArray();
      for (const auto& row : lower) w.Numbers(row);
      w.EndArray().Key("upper").BeginArray();
      for (const auto& row : upper) w.Numbers(row);
      w.EndArray().EndObject().EndObject();
      return w.str();
    }
    if (what != "design") return "";
    auto scaling = [&w](const char* axis, const rotorlab::laws::FlcScaling& s) {
      w.Key(axis).BeginObject().Key("ke").Number(s.ke).Key("kd").Number(s.kd).Key("ku").Number(s.ku).EndObject();
    };
    w.BeginObject().Key("type").String(kType2 ? "interval_type2" : "type1");
    w.Key("scaling").BeginObject();
    scaling("el", c.elevation);
    scaling("az", c.azimuth);
    w.EndObject();
    w.Key("centers").Numbers(std::vector<double>(c.partition.centers.begin(), c.partition.centers.end())).Key("half_width").Number(c.partition.half_width);
    w.Key("rules").Numbers(PrintedRules(c.rules));
    if (kType2) {
      w.Key("footprint").Number(c.footprint);
      w.Key("type_reduction").String(c.reduction == rotorlab::control::TypeReduction::kKarnikMendel ? "km" : "ekm");
    }
    w.Key("output").String(c.incremental ? "incremental" : "absolute").Key("trim_feedforward").Bool(c.trim_feedforward);
    w.Key("derivative_tau_s").Number(c.derivative_tau_s).Key("filter_s").BeginObject().Key("el").Number(c.filter_el_s).Key("az").Number(c.filter_az_s).EndObject().EndObject();
    return w.str();
  }

 private:
  FlcConfig ReadConfig(ParamSet& p) const override {
    FlcConfig c;
    c.type2 = kType2;
    c.elevation.ke = p.Number("ke_el");
    c.elevation.kd = p.Number("kd_el");
    c.elevation.ku = p.Number("ku_el");
    c.azimuth.ke = p.Number("ke_az");
    c.azimuth.kd = p.Number("kd_az");
    c.azimuth.ku = p.Number("ku_az");
    const auto centers = p.Numbers("centers", {-1.0, -0.5, 0.0, 0.5, 1.0}, 5);
    if (!std::is_sorted(centers.begin(), centers.end())) throw rotorlab::plugin::ParamError("parameter 'centers': expected ascending NL..PL");
    std::copy(centers.begin(), centers.end(), c.partition.centers.begin());
    c.partition.half_width = p.Number("half_width");
    const auto rules = p.Numbers("rules", PrintedRules(c.rules), 25);
    for (size_t k = 0; k < 25; ++k) {
      if (rules[k] != std::round(rules[k])) throw rotorlab::plugin::ParamError("parameter 'rules': expected integers -2..2 (NL..PL)");
      c.rules[4 - k / 5][k % 5] = static_cast<uint8_t>(rules[k] + 2.0);
    }
    c.derivative_tau_s = p.Number("derivative_tau");
    c.filter_el_s = p.Number("filter_el");
    c.filter_az_s = p.Number("filter_az");
    c.incremental = p.String("output") == "incremental";
    c.trim_feedforward = p.Bool("trim_feedforward");
    c.bumpless_tau_s = p.Number("bumpless_tau");
    c.plant.printed_main_polynomial = p.Bool("printed_main_polynomial");
    if constexpr (kType2) {
      c.footprint = p.Number("footprint");
      c.reduction = p.String("type_reduction") == "km" ? rotorlab::control::TypeReduction::kKarnikMendel
                                                                             : rotorlab::control::TypeReduction::kEnhancedKarnikMendel;
    }
    for (size_t i = 0; i < 2; ++i) {
      c.u_min[i] = rig().u_min[i];
      c.u_max[i] = rig().u_max[i];
    }
    c.plant.input_limit = std::min(std::abs(rig().u_min[0]), std::abs(rig().u_max[0]));
    return c;
  }
};

}  // namespace

#if ROTORLAB_FLC_TYPE2
ROTORLAB_EXPORT_CONTROLLER(FlcPlugin, "flc_it2", "1.0.0", 2, 2, 2, kCommon)
#else
ROTORLAB_EXPORT_CONTROLLER(FlcPlugin, "flc_t1", "1.0.0", 2, 2, 2, kCommon)
#endif
