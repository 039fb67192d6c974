#pragma once
// Feedback TRMS 33-949, model T-A: Feedback's "simplified" momentum model, thesis eqs. 2.17–2.20,
// with the manual's parameters (S2/S3, cross-reaction from S1) as in docs/models.md §1.2. Selected by
// trms.model = "TA". Odd torque maps a τ|τ| + b τ (D9); Coulomb terms sign(v) as tanh(v/ε_v) (§0).
//
// States (mirroring T-B): az [rad], el [rad], az_rate [rad/s], el_rate [rad/s], tail_momentum τ2,
// main_momentum τ1, reaction_filter ξ (the lead-lag state of M_R).
// Inputs: u = [main u_v, tail u_h] [V], saturated to ±2.5 V [ASSUMPTION, trms.input_limit].
// Outputs: y = [az, el]. Disturbances: d = [az_torque_nm, el_torque_nm] [N·m].

#include <array>
#include <string_view>
#include <vector>

#include "rotorlab/plants/plant.hpp"
#include "rotorlab/plants/plant_settings.hpp"

namespace rotorlab::plants::trms_ta {

enum StateIndex : size_t {
  kAz = 0, kEl = 1, kAzRate = 2, kElRate = 3, kTailMomentum = 4, kMainMomentum = 5, kReactionFilter = 6, kNumStates = 7
};
enum InputIndex : size_t { kMain = 0, kTail = 1, kNumInputs = 2 };

/// Feedback manual values (docs/models.md §1.2 table). Not in the thesis.
struct TaParams {
  double i1_kgm2 = 6.8e-2;   ///< elevation inertia I1 [kg·m²]
  double i2_kgm2 = 2e-2;     ///< azimuth inertia I2 [kg·m²]
  double a1 = 0.0135, b1 = 0.0924;  ///< main torque map M1 = a1 τ1|τ1| + b1 τ1 [N·m]
  double a2 = 0.02, b2 = 0.09;      ///< tail torque map M2 = a2 τ2|τ2| + b2 τ2 [N·m]
  double mg_nm = 0.32;       ///< gravity torque Mg [N·m]
  double b1_el = 6e-3;       ///< B1ψ viscous friction, elevation [N·m·s/rad]
  double b2_el = 1e-3;       ///< B2ψ Coulomb friction, elevation [N·m]
  double b1_az = 1e-1;       ///< B1φ viscous friction, azimuth [N·m·s/rad]
  double b2_az = 1e-2;       ///< B2φ Coulomb friction, azimuth [N·m]
  double k_gy = 0.05;        ///< gyroscopic coefficient Kgy [s/rad]
  double k1 = 1.1, k2 = 0.8; ///< motor gains
  double t11 = 1.1, t10 = 1.0;  ///< main motor T11 τ̇1 = k1 u_v − T10 τ1
  double t21 = 1.0, t20 = 1.0;  ///< tail motor T21 τ̇2 = k2 u_h − T20 τ2
  double tp_s = 2.0, t0_s = 3.5, k_c = -0.2;  ///< cross reaction M_R = k_c (T0 s + 1)/(Tp s + 1) τ1
  double coulomb_epsilon_radps = 1e-3;  ///< ε_v of tanh(v/ε_v) [rad/s]
  double input_limit_v = 2.5;           ///< |u| ≤ input_limit_v [V]
  /// Mechanical stops [rad, T-A's coordinates: elevation from rest]: T-B's, shifted by T-B's rest
  /// elevation 0.5325 rad (docs/plants.md, "Mechanical stops"). [ASSUMPTION, as T-B's.]
  double el_stop_min_rad = -1.0382963267948966, el_stop_max_rad = 1.5325;
  double az_stop_min_rad = -2.5, az_stop_max_rad = 2.5;
  /// Speed bounds [rad/s] (docs/plants.md, "Speed bounds"): the model reaches 4.3 (elevation) and
  /// 8.0 (azimuth) under random bang-bang inputs; these keep a margin over that.
  double el_speed_max_radps = 6.0, az_speed_max_radps = 15.0;
};

std::vector<NumberRef> ParameterRefs(TaParams& p);

/// Eqs. 2.17–2.20; d may be empty. Realtime-safe.
void DerivativeTA(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                  const TaParams& p, Evaluation mode = kSimulation) noexcept;

/// The trim of docs/models.md §1.2 without regard to the input limits: τ1* from M1(τ1*) = Mg sin el*,
/// M_R* = k_c τ1*, τ2* from M2(τ2*) = M_R*. Realtime-safe.
struct TaTrim {
  double main_momentum, tail_momentum, main_input_v, tail_input_v;
};
TaTrim TrimTA(double elevation_rad, const TaParams& p) noexcept;

class TrmsTA final : public NamedPlant<TrmsTA> {
 public:
  explicit TrmsTA(const TaParams& params = {}) noexcept
      : params_(params),
        stops_{{{kAz, kAzRate, 0, params.az_stop_min_rad, params.az_stop_max_rad, params.az_speed_max_radps},
                {kEl, kElRate, 1, params.el_stop_min_rad, params.el_stop_max_rad, params.el_speed_max_radps}}} {}

  [[nodiscard]] std::string_view name() const noexcept override { return "trms"; }
  [[nodiscard]] std::string_view description() const noexcept override {
    return "TRMS 33-949, model T-A (Feedback simplified model, thesis 2.17-2.20, docs/models.md 1.2)";
  }
  [[nodiscard]] std::string_view input_unit() const noexcept override { return "V"; }
  void Evaluate(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                Evaluation mode) const noexcept override {
    DerivativeTA(x, u, d, xdot, params_, mode);
  }
  void Output(std::span<const double> x, std::span<double> y) const noexcept override {
    y[0] = x[kAz];
    y[1] = x[kEl];
  }
  [[nodiscard]] double input_min(size_t) const noexcept override { return -params_.input_limit_v; }
  [[nodiscard]] double input_max(size_t) const noexcept override { return params_.input_limit_v; }
  void SafeInput(std::span<double> u) const noexcept override { u[kMain] = u[kTail] = 0.0; }
  void RestState(std::span<double> x) const noexcept override {
    for (double& v : x) v = 0.0;  // the origin is T-A's rest: gravity is Mg sin(el)
  }
  [[nodiscard]] std::span<const MechanicalStop> stops() const noexcept override { return stops_; }
  [[nodiscard]] std::string_view trim_coordinate() const noexcept override { return "elevation"; }
  /// kUnreachable when the trim needs more than the input limit (el* = 0.5 needs u_h* = −2.62 V).
  Status<TrimError> Trim(double coordinate, std::span<double> x, std::span<double> u) const noexcept override;
  [[nodiscard]] const TaParams& params() const noexcept { return params_; }

  static constexpr std::array<std::string_view, kNumStates> kStateNames{"az", "el", "az_rate", "el_rate", "tail_momentum",
                                                                        "main_momentum", "reaction_filter"};
  static constexpr std::array<std::string_view, kNumInputs> kInputNames{"main", "tail"};
  static constexpr std::array<std::string_view, 2> kOutputNames{"az", "el"};
  static constexpr std::array<std::string_view, 2> kOutputUnits{"rad", "rad"};
  static constexpr std::array<int, 2> kAxisInputs{1, 0};  // az ← tail, el ← main
  static constexpr std::array<std::string_view, 2> kDisturbanceNames{"az_torque_nm", "el_torque_nm"};

 private:
  TaParams params_;
  std::array<MechanicalStop, 2> stops_;
};

}  // namespace rotorlab::plants::trms_ta
