#pragma once
// Feedback TRMS 33-949 twin-rotor, model T-B: thesis eqs. 2.21–2.24 with Table 2.1, as cleaned up in
// docs/models.md §1.1 (corrected ω_m polynomial, D3; torques inside their inertia brackets, D5).
//
// States (thesis order): az [rad], el [rad, from the horizontal, + = main rotor up], az_rate [rad/s],
// el_rate [rad/s], tail_drive [drive units] (x5, lagged tail input), main_drive [drive units] (x6).
// Inputs: u = [main, tail] in normalized drive units, saturated to ±1 (D4).
// Outputs: y = [az, el] (el shifted by elevation_offset_rad when trms.elevation_zero = "rest", D7).
// Disturbances: d = [az_torque_nm, el_torque_nm], external torques about the two axes [N·m].

#include <array>
#include <string_view>
#include <vector>

#include "rotorlab/common/result.hpp"
#include "rotorlab/plants/plant.hpp"
#include "rotorlab/plants/plant_settings.hpp"

namespace rotorlab::plants::trms {

enum StateIndex : size_t { kAz = 0, kEl = 1, kAzRate = 2, kElRate = 3, kTailDrive = 4, kMainDrive = 5, kNumStates = 6 };
enum InputIndex : size_t { kMain = 0, kTail = 1, kNumInputs = 2 };
enum OutputIndex : size_t { kAzOut = 0, kElOut = 1, kNumOutputs = 2 };
enum DisturbanceIndex : size_t { kAzTorque = 0, kElTorque = 1, kNumDisturbances = 2 };

/// Table 2.1 constants and the options of docs/models.md §1.1. Defaults are the spec's.
struct TbParams {
  double l_m_m = 0.236;          ///< main-rotor arm [m]
  double l_t_m = 0.25;           ///< tail-rotor arm [m]
  double k_v = 0.0095;           ///< vertical-axis friction [N·m·s/rad]
  double k_h = 0.0054;           ///< horizontal-axis friction [N·m·s/rad]
  double j_mr_kgm2 = 1.6543e-5;  ///< main-rotor inertia [kg·m²]
  double j_tr_kgm2 = 2.65e-5;    ///< tail-rotor inertia [kg·m²]
  double t_mr_s = 1.432;         ///< main motor time constant [s]
  double t_tr_s = 0.3842;        ///< tail motor time constant [s]
  double d_kgm2 = 1.6065e-3;     ///< D in j_h(el) = D sin² el + E cos² el + G [kg·m²]
  double e_kgm2 = 4.90092e-2;    ///< E [kg·m²]
  double g_kgm2 = 6.3306e-3;     ///< G [kg·m²]
  double s_f = 8.43318e-4;       ///< balance scale 5/(2.895·2048) [-]
  double gravity_mps2 = 9.81;
  double inv_j_v = 9.1;          ///< 1/J_v [1/(kg·m²)]
  double gravity_cos_kgm = 0.0099;
  double gravity_sin_kgm = 0.0168;
  double centrifugal_kgm2 = 0.0252;
  double input_limit = 1.0;      ///< |u| ≤ input_limit [drive units]
  bool clamp_speeds = true;      ///< clamp ω to the manual's ranges before F(ω) (docs/models.md §1.1)
  bool printed_main_polynomial = false;  ///< use the thesis's printed ω_m (99.99, −1283.64) instead of the source's
  double main_speed_min_radps = -568.0, main_speed_max_radps = 668.0;
  double tail_speed_min_radps = -1381.0, tail_speed_max_radps = 1630.0;
  double elevation_offset_rad = 0.0;  ///< added to the measured elevation (D7: +0.5325 for "rest")
  /// Mechanical stops [rad, model coordinates: elevation from the horizontal] (docs/plants.md,
  /// "Mechanical stops"). [ASSUMPTION: neither the thesis nor a manual we could read gives them.]
  double el_stop_min_rad = -1.5707963267948966, el_stop_max_rad = 1.0;  // down: hanging straight down
  double az_stop_min_rad = -2.5, az_stop_max_rad = 2.5;
  /// Speed bounds [rad/s] (docs/plants.md, "Speed bounds"): the model reaches 3.5 (elevation) and
  /// 10.1 (azimuth) under random bang-bang inputs; these keep a margin over that.
  double el_speed_max_radps = 6.0, az_speed_max_radps = 15.0;
};

/// D6: the S1/S4 parameter set swaps k_h ↔ k_v and j_mr ↔ j_tr (k_v = 0.00545 there).
void UseS1Parameters(TbParams& p) noexcept;
/// The numeric parameters by name, for [trms.nominal] and [trms.scale].
std::vector<NumberRef> ParameterRefs(TbParams& p);

/// Rotor speed and thrust maps with their derivatives (eq. 2.24).
struct RotorMap {
  double speed_radps;       ///< ω(u), clamped when enabled
  double dspeed_du;         ///< dω/du (0 while clamped)
  double thrust;            ///< F(ω) [balance units]
  double dthrust_dspeed;    ///< dF/dω
};
RotorMap MainRotor(double main_drive, const TbParams& p) noexcept;
RotorMap TailRotor(double tail_drive, const TbParams& p) noexcept;

/// Eqs. 2.21–2.23 (docs/models.md §1.1); d may be empty. Realtime-safe.
void DerivativeTB(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                  const TbParams& p, Evaluation mode = kSimulation) noexcept;
inline void DerivativeTB(std::span<const double> x, std::span<const double> u, std::span<double> xdot, const TbParams& p) noexcept {
  DerivativeTB(x, u, {}, xdot, p);
}

/// Hover trim at elevation el* (docs/models.md §1.1): u_h* = 0 and the main input u_v* with
/// l_m S_f F_v(ω_m(u_v*)) = g (0.0099 cos el* + 0.0168 sin el*). Realtime-safe (bisection, 80 steps).
Result<double, TrimError> MainTrimInput(double elevation_rad, const TbParams& p) noexcept;

/// The zero-input rest elevation atan2(−0.0099, 0.0168) = −0.5325 rad.
double RestElevation(const TbParams& p) noexcept;

class TrmsTB final : public NamedPlant<TrmsTB> {
 public:
  explicit TrmsTB(const TbParams& params = {}) noexcept
      : params_(params),
        stops_{{{kAz, kAzRate, kAzOut, params.az_stop_min_rad, params.az_stop_max_rad, params.az_speed_max_radps},
                {kEl, kElRate, kElOut, params.el_stop_min_rad, params.el_stop_max_rad, params.el_speed_max_radps}}} {}

  [[nodiscard]] std::string_view name() const noexcept override { return "trms"; }
  [[nodiscard]] std::string_view description() const noexcept override {
    return "TRMS 33-949, model T-B (thesis 2.21-2.24, docs/models.md 1.1)";
  }
  [[nodiscard]] std::string_view input_unit() const noexcept override { return "drive units"; }
  void Evaluate(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                Evaluation mode) const noexcept override {
    DerivativeTB(x, u, d, xdot, params_, mode);
  }
  void Output(std::span<const double> x, std::span<double> y) const noexcept override {
    y[kAzOut] = x[kAz];
    y[kElOut] = x[kEl] + params_.elevation_offset_rad;
  }
  [[nodiscard]] double input_min(size_t) const noexcept override { return -params_.input_limit; }
  [[nodiscard]] double input_max(size_t) const noexcept override { return params_.input_limit; }
  void SafeInput(std::span<double> u) const noexcept override {
    u[kMain] = 0.0;  // motors off: the beam settles at its rest position
    u[kTail] = 0.0;
  }
  void RestState(std::span<double> x) const noexcept override {
    for (double& v : x) v = 0.0;
    x[kEl] = RestElevation(params_);  // the beam hangs at −0.5325 rad with the motors off
  }
  [[nodiscard]] std::span<const MechanicalStop> stops() const noexcept override { return stops_; }
  [[nodiscard]] std::string_view trim_coordinate() const noexcept override { return "elevation"; }
  /// Hover at the measured elevation `coordinate` [rad] (so with elevation_zero = "rest", 0 is rest).
  Status<TrimError> Trim(double coordinate, std::span<double> x, std::span<double> u) const noexcept override;
  [[nodiscard]] const TbParams& params() const noexcept { return params_; }

  static constexpr std::array<std::string_view, kNumStates> kStateNames{"az", "el", "az_rate", "el_rate", "tail_drive", "main_drive"};
  static constexpr std::array<std::string_view, kNumInputs> kInputNames{"main", "tail"};
  static constexpr std::array<std::string_view, kNumOutputs> kOutputNames{"az", "el"};
  static constexpr std::array<std::string_view, kNumOutputs> kOutputUnits{"rad", "rad"};
  static constexpr std::array<int, 2> kAxisInputs{1, 0};  // az ← tail, el ← main
  static constexpr std::array<std::string_view, kNumDisturbances> kDisturbanceNames{"az_torque_nm", "el_torque_nm"};

 private:
  TbParams params_;
  std::array<MechanicalStop, 2> stops_;
};

}  // namespace rotorlab::plants::trms
