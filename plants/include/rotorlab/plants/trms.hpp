#pragma once
// Feedback TRMS 33-949 twin-rotor, model T-B: thesis eqs. 2.21–2.24 with Table 2.1, as cleaned up in
// docs/models.md §1.1 (corrected ω_m polynomial, D3; torques inside their inertia brackets, D5).
//
// States (thesis order): az [rad], el [rad, from the horizontal, + = main rotor up], az_rate [rad/s],
// el_rate [rad/s], tail_drive [drive units] (x5, lagged tail input), main_drive [drive units] (x6).
// Inputs: u = [main, tail] in normalized drive units, saturated to ±1 (D4).
// Outputs: y = [az, el] (el shifted by elevation_offset_rad when trms.elevation_zero = "rest", D7).
// Disturbances: d = [az_torque_nm, el_torque_nm], external torques about the two axes [N·m].

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>
#include <utility>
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

/// The numeric parameters a deployment may set by name ([trms.nominal], [trms.scale]) and
/// `rotorlab identify` may estimate, in one table: name, unit, member. Their values, as the model's
/// scalar type T, are TbCoefficients<T>, indexed by TbField.
enum TbField : size_t {
  kLm, kLt, kKv, kKh, kJmr, kJtr, kTmr, kTtr, kD, kE, kG, kSf, kGravity, kInvJv, kGravityCos, kGravitySin, kCentrifugal, kNumTbFields
};
using TbParamField = ParamField<TbParams>;
inline constexpr std::array<TbParamField, kNumTbFields> kTbFields{{
    {"l_m", "m", &TbParams::l_m_m},
    {"l_t", "m", &TbParams::l_t_m},
    {"k_v", "N m s/rad", &TbParams::k_v},
    {"k_h", "N m s/rad", &TbParams::k_h},
    {"j_mr", "kg m^2", &TbParams::j_mr_kgm2},
    {"j_tr", "kg m^2", &TbParams::j_tr_kgm2},
    {"T_mr", "s", &TbParams::t_mr_s},
    {"T_tr", "s", &TbParams::t_tr_s},
    {"D", "kg m^2", &TbParams::d_kgm2},
    {"E", "kg m^2", &TbParams::e_kgm2},
    {"G", "kg m^2", &TbParams::g_kgm2},
    {"S_f", "-", &TbParams::s_f},
    {"g", "m/s^2", &TbParams::gravity_mps2},
    {"inv_J_v", "1/(kg m^2)", &TbParams::inv_j_v},
    {"gravity_cos", "kg m", &TbParams::gravity_cos_kgm},
    {"gravity_sin", "kg m", &TbParams::gravity_sin_kgm},
    {"centrifugal", "kg m^2", &TbParams::centrifugal_kgm2},
}};
template <typename T>
using TbCoefficients = std::array<T, kNumTbFields>;

/// The parameters' values as T. Realtime-safe.
template <typename T>
TbCoefficients<T> CoefficientsOf(const TbParams& p) noexcept {
  return ValuesOf<T>(kTbFields, p);
}

/// The numeric parameters by name, for [trms.nominal] and [trms.scale] (kTbFields).
std::vector<NumberRef> ParameterRefs(TbParams& p);

/// Rotor speed and thrust maps with their derivatives (eq. 2.24), for the drive state's type T.
template <typename T>
struct RotorMapT {
  T speed_radps;       ///< ω(u), clamped when enabled
  T dspeed_du;         ///< dω/du (0 while clamped)
  T thrust;            ///< F(ω) [balance units]
  T dthrust_dspeed;    ///< dF/dω
};
using RotorMap = RotorMapT<double>;

namespace detail {
// Polynomial coefficients, ascending powers (c0 + c1 x + …), eq. 2.24 with docs/models.md D3.
inline constexpr std::array<double, 7> kMainSpeedSource{0.0, 1283.41, 63.45, -1238.64, -129.26, 599.73, 90.99};
inline constexpr std::array<double, 7> kMainSpeedPrinted{0.0, 1283.41, 63.45, -1283.64, -129.26, 599.73, 99.99};
inline constexpr std::array<double, 6> kTailSpeed{0.0, 3768.83, 262.27, -4283.15, -194.69, 2020.0};
inline constexpr std::array<double, 6> kMainThrust{0.0, 9.544e-2, -1.632e-4, 4.123e-6, 1.09e-9, -3.48e-12};
inline constexpr std::array<double, 6> kTailThrust{0.0, 8.01e-2, -1.808e-4, 2.511e-7, -1.595e-11, -3.0e-14};

// Value and derivative of a polynomial by Horner's scheme.
template <typename T, size_t N>
std::pair<T, T> Horner(const std::array<double, N>& c, const T& x) noexcept {
  T value = T(c[N - 1]);
  T derivative = T(0.0);
  for (size_t i = N - 1; i-- > 0;) {
    derivative = derivative * x + value;
    value = value * x + c[i];
  }
  return {value, derivative};
}

template <typename T, size_t NS, size_t NT>
RotorMapT<T> Rotor(const std::array<double, NS>& speed, const std::array<double, NT>& thrust, const T& drive, bool clamp, double speed_min,
                   double speed_max) noexcept {
  const auto [w, dw] = Horner(speed, drive);
  RotorMapT<T> map{w, dw, T(0.0), T(0.0)};
  if (clamp && (w < T(speed_min) || w > T(speed_max))) {
    map.speed_radps = w < T(speed_min) ? T(speed_min) : T(speed_max);
    map.dspeed_du = T(0.0);
  }
  const auto [f, df] = Horner(thrust, map.speed_radps);
  map.thrust = f;
  map.dthrust_dspeed = df;
  return map;
}
}  // namespace detail

/// Realtime-safe.
template <typename T>
RotorMapT<T> MainRotor(const T& main_drive, const TbParams& p) noexcept {
  return detail::Rotor(p.printed_main_polynomial ? detail::kMainSpeedPrinted : detail::kMainSpeedSource, detail::kMainThrust, main_drive,
                       p.clamp_speeds, p.main_speed_min_radps, p.main_speed_max_radps);
}
/// Realtime-safe.
template <typename T>
RotorMapT<T> TailRotor(const T& tail_drive, const TbParams& p) noexcept {
  return detail::Rotor(detail::kTailSpeed, detail::kTailThrust, tail_drive, p.clamp_speeds, p.tail_speed_min_radps, p.tail_speed_max_radps);
}

/// Eqs. 2.21–2.23 (docs/models.md §1.1) for a state and parameter values of type T (double for
/// the simulator, a Ceres Jet for `rotorlab identify`); inputs and disturbances are data. `d` may be
/// null. The options (clamping, the polynomial, the input limit) come from `p`, the numbers from
/// `c`. Realtime-safe.
template <typename T>
void DerivativeTBOf(const T* x, const double* u, const double* d, T* xdot, const TbParams& p, const TbCoefficients<T>& c, Evaluation mode) noexcept {
  using std::cos;
  using std::sin;
  const double u_main = mode.saturate_inputs ? std::clamp(u[kMain], -p.input_limit, p.input_limit) : u[kMain];
  const double u_tail = mode.saturate_inputs ? std::clamp(u[kTail], -p.input_limit, p.input_limit) : u[kTail];
  const double az_torque = d != nullptr ? d[kAzTorque] : 0.0;
  const double el_torque = d != nullptr ? d[kElTorque] : 0.0;
  const T& el = x[kEl];
  const T& az_rate = x[kAzRate];
  const T& el_rate = x[kElRate];
  const T sin_el = sin(el);
  const T cos_el = cos(el);
  const RotorMapT<T> main = MainRotor(x[kMainDrive], p);
  const RotorMapT<T> tail = TailRotor(x[kTailDrive], p);
  const T j_h = c[kD] * sin_el * sin_el + c[kE] * cos_el * cos_el + c[kG];

  xdot[kAz] = az_rate;
  xdot[kEl] = el_rate;
  // Eq. 2.21c with every torque inside the 1/j_h bracket (D5): tail thrust, friction, the
  // centrifugal coupling, the gyroscopic term and the main rotor's reaction torque.
  xdot[kAzRate] = (c[kLt] * c[kSf] * tail.thrust * cos_el - c[kKh] * az_rate - (c[kD] - c[kE]) * az_rate * el_rate * sin(2.0 * el) -
                   c[kJmr] * main.speed_radps * el_rate * sin_el + (c[kJmr] / c[kTmr]) * (u_main - x[kMainDrive]) * main.dspeed_du * cos_el + az_torque) /
                  j_h;
  // Eq. 2.21d: main thrust, gravity, friction, centrifugal term, tail rotor's reaction torque.
  xdot[kElRate] = c[kInvJv] * (c[kLm] * c[kSf] * main.thrust - c[kGravity] * (c[kGravityCos] * cos_el + c[kGravitySin] * sin_el) - c[kKv] * el_rate -
                               c[kCentrifugal] * az_rate * az_rate * sin(2.0 * el) +
                               (c[kJtr] / c[kTtr]) * (u_tail - x[kTailDrive]) * tail.dspeed_du + el_torque);
  xdot[kTailDrive] = (u_tail - x[kTailDrive]) / c[kTtr];
  xdot[kMainDrive] = (u_main - x[kMainDrive]) / c[kTmr];
}

/// Eqs. 2.21–2.23 (docs/models.md §1.1); d may be empty. Realtime-safe.
inline void DerivativeTB(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                         const TbParams& p, Evaluation mode = kSimulation) noexcept {
  DerivativeTBOf(x.data(), u.data(), d.size() > kElTorque ? d.data() : nullptr, xdot.data(), p, CoefficientsOf<double>(p), mode);
}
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
