#pragma once
// The fuzzy controllers of thesis ch. 5 for the TRMS T-B (docs/models.md §4.3, D20, D21): two
// independent SISO FLCs, elevation → main and azimuth → tail, each on the normalized error
// ê = K_e (r − y) and its derivative ê̇ = K_d (ṙ − ẏ) (a filtered differentiator of e, τ = 0.02 s),
// both clipped to [−1, 1]; y passes a first-order low-pass (filter_el_s, filter_az_s) first, so that an
// encoder's count steps reach the differentiator smoothed rather than as kicks. Output (default, PD-type with trim feedforward, D21):
//   u_main = u_v*(r_el) + K_u,el · Y_el,   u_tail = K_u,az · Y_az,   clipped to the rig's limits;
// or incremental (PI-type): u̇ = K_u · Y. Type 1 (Mamdani, COA) or interval type 2 (KM / EKM).
// A PD-type law has no state to seed, so a bumpless start adds the difference to the last command
// and lets it decay with bumpless_tau_s.
// Construction is configuration time; Activate and Update are realtime-safe.

#include <array>
#include <optional>

#include "rotorlab/control/fuzzy.hpp"
#include "rotorlab/control/lead_lag.hpp"
#include "rotorlab/plants/trms.hpp"

namespace rotorlab::laws {

struct FlcScaling {
  double ke = 1.0;  ///< error gain [1/rad]
  double kd = 1.0;  ///< derivative gain [s/rad]
  double ku = 1.0;  ///< output gain [drive units]
};

struct FlcConfig {
  bool type2 = false;
  double footprint = 0.2;  ///< IT2 δ
  control::TypeReduction reduction = control::TypeReduction::kEnhancedKarnikMendel;
  control::FuzzyPartition partition{};
  control::FuzzyRuleTable rules = control::ThesisRuleTable();
  FlcScaling elevation{0.5, 2.0, 0.5};  ///< docs/models.md §4.3 defaults [ASSUMPTION]
  FlcScaling azimuth{2.0, 3.0, 1.0};
  double derivative_tau_s = 0.02;
  double filter_el_s = 0.02, filter_az_s = 0.05;  ///< the measurements' low-passes (0: none): calm on encoder noise
  bool incremental = false;
  bool trim_feedforward = true;
  double bumpless_tau_s = 0.5;
  double u_min[2] = {-1.0, -1.0}, u_max[2] = {1.0, 1.0};  ///< [main, tail]
  plants::trms::TbParams plant{};
};

class FlcLaw {
 public:
  /// @throws std::invalid_argument (bad rule table, footprint, scaling).
  explicit FlcLaw(const FlcConfig& config);

  void Activate(const std::array<double, 2>& y, const std::array<double, 2>& r, const std::array<double, 2>& u_last) noexcept;
  /// [az, el] in, [main, tail] out.
  std::array<double, 2> Update(const std::array<double, 2>& y, const std::array<double, 2>& r, double dt_s) noexcept;

  /// The normalized controller output Y for normalized ê, ê̇ (the control surface).
  [[nodiscard]] double Surface(double e, double de) const noexcept;
  /// The lower and upper μ of the five input terms at normalized x (equal for type 1). Realtime-safe.
  void Memberships(double x, std::array<double, control::kFuzzyTerms>& lower, std::array<double, control::kFuzzyTerms>& upper) const noexcept;
  [[nodiscard]] const FlcConfig& config() const noexcept { return config_; }

 private:
  struct Axis {
    double filtered_error = 0.0;  // the differentiator's state
    control::LeadLag measurement;  // (filter_•_s s + 1)⁻¹, unused at 0
    double offset = 0.0;          // bumpless: decays to 0
    double u = 0.0;               // incremental form's integrator
    bool primed = false;
  };
  double AxisOutput(Axis& axis, const FlcScaling& s, double reference, double measured, double feedforward, size_t input, double dt_s) noexcept;
  FlcConfig config_;
  std::optional<control::Type1Flc> t1_;
  std::optional<control::IntervalType2Flc> it2_;
  Axis az_, el_;
  double trim_for_el_rad_ = 1e300, feedforward_main_ = 0.0;
};

}  // namespace rotorlab::laws
