#pragma once
// Humusoft CE-150 helicopter: thesis eqs. 2.1–2.16 as cleaned up in docs/models.md §2 (D9–D13, D17).
//
// States (thesis order): el (ψ) [rad, from the downward vertical: 0 = hanging], el_rate [rad/s],
// az (φ) [rad], az_rate [rad/s], main_speed ω1 [MU], main_accel ω̇1 [MU/s], tail_speed ω2 [MU],
// tail_accel ω̇2 [MU/s]. The motors are critically damped second-order lags 1/(T s + 1)² with
// unit DC gain, so rotor speeds carry the input's unit.
// Inputs: u = [main, tail] in machine units, saturated to ±1 MU (D17). Outputs: y = [el, az].
// Disturbances: d = [el_torque, az_torque] in the model's torque units (divided by I and I_φ).

#include <array>
#include <string_view>
#include <vector>

#include "rotorlab/plants/plant.hpp"
#include "rotorlab/plants/plant_settings.hpp"

namespace rotorlab::plants::ce150 {

enum StateIndex : size_t {
  kEl = 0, kElRate = 1, kAz = 2, kAzRate = 3, kMainSpeed = 4, kMainAccel = 5, kTailSpeed = 6, kTailAccel = 7, kNumStates = 8
};
enum InputIndex : size_t { kMain = 0, kTail = 1, kNumInputs = 2 };

struct Ce150Params {
  // Constants printed below thesis eq. 2.15.
  double a1 = 0.1165, b1 = 0.062;   ///< main-rotor lift torque b1 ω1 + a1 ω1|ω1|
  double a2 = 0.268, b2 = 0.0408;   ///< tail-rotor torque b2 ω2 + a2 ω2|ω2|
  double a3 = 0.1959, b3 = 0.0202;  ///< main-rotor reaction on the azimuth b3 ω1 + a3 ω1|ω1|
  double t1_s = 0.1, t2_s = 0.25;   ///< motor time constants [s]
  double i = 184.0;                 ///< "I" as printed (see inertia_mode)
  double i_az = 494.3;              ///< "I_φ" as printed
  double b_el = 0.08, b_az = 0.04;  ///< viscous friction B_ψ, B_φ
  double k_g = 0.3185;              ///< gyroscopic coefficient K_G
  double tau_g = 0.071;             ///< gravity torque τ_g
  double input_limit_mu = 1.0;      ///< |u| ≤ 1 MU (D17)
  // Options (docs/models.md D11–D13).
  bool reciprocal_inertia = false;  ///< inertia_mode = "reciprocal": multiply by I, I_φ instead of dividing (D11)
  double gyro_sign = 1.0;           ///< σ_G: +1 as eq. 2.1 (default), −1 as eq. 2.12b prints (D12)
  bool full_azimuth_geometry = false;  ///< I_φ sin ψ and the tail torque × sin ψ, sin ψ ≥ 0.05 (D13) [ASSUMPTION]
  /// Mechanical stops [rad; ψ from the downward vertical] (docs/plants.md, "Mechanical stops").
  /// [ASSUMPTION: neither the thesis nor a manual we could read gives them.]
  double el_stop_min_rad = -1.75, el_stop_max_rad = 1.75;
  double az_stop_min_rad = -2.5, az_stop_max_rad = 2.5;
  /// Speed bounds [rad/s] (docs/plants.md, "Speed bounds"): the model, with I = 184 dividing,
  /// reaches 0.05 (elevation) and 0.07 (azimuth) at most; the bounds stand well above so that an
  /// encoder count or sensor noise over the rate window cannot reach them.
  double el_speed_max_radps = 0.3, az_speed_max_radps = 0.3;
};

/// The speed bounds with inertia_mode = "reciprocal" [rad/s]: that model reaches 31.5 (elevation)
/// and 12.4 (azimuth) under random bang-bang inputs.
inline constexpr double kReciprocalElSpeedMaxRadps = 50.0, kReciprocalAzSpeedMaxRadps = 20.0;

std::vector<NumberRef> ParameterRefs(Ce150Params& p);

/// Eq. 2.12 (cleaned); d may be empty. Realtime-safe.
void DerivativeCE150(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                     const Ce150Params& p, Evaluation mode = kSimulation) noexcept;

/// Eq. 2.14 ("+" roots): the rotor speeds (= inputs) that hold the elevation ψ*. Realtime-safe.
struct Ce150Trim {
  double main_mu, tail_mu;
};
Ce150Trim TrimCE150(double elevation_rad, const Ce150Params& p) noexcept;

class Ce150 final : public NamedPlant<Ce150> {
 public:
  explicit Ce150(const Ce150Params& params = {}) noexcept
      : params_(params),
        stops_{{{kEl, kElRate, 0, params.el_stop_min_rad, params.el_stop_max_rad, params.el_speed_max_radps},
                {kAz, kAzRate, 1, params.az_stop_min_rad, params.az_stop_max_rad, params.az_speed_max_radps}}} {}

  [[nodiscard]] std::string_view name() const noexcept override { return "ce150"; }
  [[nodiscard]] std::string_view description() const noexcept override {
    return "Humusoft CE-150 helicopter (thesis 2.1-2.16, docs/models.md 2)";
  }
  [[nodiscard]] std::string_view input_unit() const noexcept override { return "MU"; }
  void Evaluate(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                Evaluation mode) const noexcept override {
    DerivativeCE150(x, u, d, xdot, params_, mode);
  }
  void Output(std::span<const double> x, std::span<double> y) const noexcept override {
    y[0] = x[kEl];
    y[1] = x[kAz];
  }
  [[nodiscard]] double input_min(size_t) const noexcept override { return -params_.input_limit_mu; }
  [[nodiscard]] double input_max(size_t) const noexcept override { return params_.input_limit_mu; }
  void SafeInput(std::span<double> u) const noexcept override { u[kMain] = u[kTail] = 0.0; }
  void RestState(std::span<double> x) const noexcept override {
    for (double& v : x) v = 0.0;  // hanging (ψ = 0) with the rotors stopped
  }
  [[nodiscard]] std::span<const MechanicalStop> stops() const noexcept override { return stops_; }
  [[nodiscard]] std::string_view trim_coordinate() const noexcept override { return "elevation"; }
  /// Eq. 2.14 at ψ* ∈ [0, π]; kUnreachable beyond ±1 MU.
  Status<TrimError> Trim(double coordinate, std::span<double> x, std::span<double> u) const noexcept override;
  [[nodiscard]] const Ce150Params& params() const noexcept { return params_; }

  static constexpr std::array<std::string_view, kNumStates> kStateNames{"el", "el_rate", "az", "az_rate",
                                                                        "main_speed", "main_accel", "tail_speed", "tail_accel"};
  static constexpr std::array<std::string_view, kNumInputs> kInputNames{"main", "tail"};
  static constexpr std::array<std::string_view, 2> kOutputNames{"el", "az"};
  static constexpr std::array<std::string_view, 2> kOutputUnits{"rad", "rad"};
  static constexpr std::array<int, 2> kAxisInputs{0, 1};  // el ← main, az ← tail
  static constexpr std::array<std::string_view, 2> kDisturbanceNames{"el_torque", "az_torque"};

 private:
  Ce150Params params_;
  std::array<MechanicalStop, 2> stops_;
};

}  // namespace rotorlab::plants::ce150
