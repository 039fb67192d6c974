#pragma once
// Quadrotor, the OS4-type model of thesis eqs. 6.1–6.2 with Table 6.1, as in docs/models.md §3: z up,
// Z-Y-X Euler angles used as body rates (the OS4 small-angle simplification), rotors 1 front CW,
// 2 left CCW, 3 rear CW, 4 right CCW; the corrected mixing with the drag coefficient d in u4 (D14);
// first-order motor/ESC lag τ_m [ASSUMPTION] with the speeds clipped to [0, Ω_max].
//
// States: x, y, z [m], roll φ, pitch θ, yaw ψ [rad], their rates [m/s, rad/s], rotor speeds
// w1..w4 [rad/s] (held constant when the lag is off, τ_m = 0).
// Inputs: u = commanded rotor speeds w1..w4 [rad/s], saturated to [0, Ω_max].
// Outputs: y = [x, y, z, roll, pitch, yaw]. Disturbances: d = [roll, pitch, yaw] torques [N·m].
// An optional ground contact (a unilateral spring-damper at z = 0) keeps a stopped quadrotor on
// the floor [ASSUMPTION: the thesis has no ground model].

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string_view>
#include <vector>

#include "rotorlab/plants/plant.hpp"
#include "rotorlab/plants/plant_settings.hpp"

namespace rotorlab::plants::quadrotor {

enum StateIndex : size_t {
  kX = 0, kY, kZ, kRoll, kPitch, kYaw, kXRate, kYRate, kZRate, kRollRate, kPitchRate, kYawRate, kW1, kW2, kW3, kW4, kNumStates
};
inline constexpr size_t kNumRotors = 4;
enum OutputIndex : size_t { kXOut = 0, kYOut, kZOut, kRollOut, kPitchOut, kYawOut, kNumOutputs };

struct QuadParams {
  double mass_kg = 0.68;
  double arm_m = 0.18;               ///< l
  double thrust_coeff = 6.9e-6;      ///< b [N·s²]
  double drag_coeff = 9.3e-8;        ///< d [N·m·s²]
  double rotor_inertia_kgm2 = 1.4e-5;  ///< J_r = J_motor + J_prop
  double ix_kgm2 = 3.5e-3, iy_kgm2 = 4.2e-3, iz_kgm2 = 7.5e-3;
  double gravity_mps2 = 9.8;         ///< the thesis' value
  double max_speed_radps = 1220.5;   ///< Ω_max = 11655 rpm
  double motor_tau_s = 0.03;         ///< τ_m; 0 = ideal motors [ASSUMPTION]
  bool ground = true;                ///< ground contact at z = 0
  double ground_stiffness_npm = 1000.0;
  double ground_damping_nspm = 50.0;
};

/// The numeric parameters a deployment may set by name ([quadrotor.nominal], [quadrotor.scale]) and
/// `rotorlab identify` may estimate, in one table; their values as the model's scalar type T are
/// QuadCoefficients<T>, indexed by QuadField.
enum QuadField : size_t {
  kMass = 0, kArm, kThrustCoeff, kDragCoeff, kRotorInertia, kIx, kIy, kIz, kGravity, kMaxSpeed, kMotorTau, kGroundStiffness, kGroundDamping,
  kNumQuadFields
};
inline constexpr std::array<ParamField<QuadParams>, kNumQuadFields> kQuadFields{{
    {"m", "kg", &QuadParams::mass_kg},
    {"l", "m", &QuadParams::arm_m},
    {"b", "N s^2", &QuadParams::thrust_coeff},
    {"d", "N m s^2", &QuadParams::drag_coeff},
    {"J_r", "kg m^2", &QuadParams::rotor_inertia_kgm2},
    {"Ix", "kg m^2", &QuadParams::ix_kgm2},
    {"Iy", "kg m^2", &QuadParams::iy_kgm2},
    {"Iz", "kg m^2", &QuadParams::iz_kgm2},
    {"g", "m/s^2", &QuadParams::gravity_mps2},
    {"max_speed", "rad/s", &QuadParams::max_speed_radps},
    {"motor_tau", "s", &QuadParams::motor_tau_s},
    {"ground_stiffness", "N/m", &QuadParams::ground_stiffness_npm},
    {"ground_damping", "N s/m", &QuadParams::ground_damping_nspm},
}};
template <typename T>
using QuadCoefficients = std::array<T, kNumQuadFields>;

/// Realtime-safe.
template <typename T>
QuadCoefficients<T> CoefficientsOf(const QuadParams& p) noexcept {
  return ValuesOf<T>(kQuadFields, p);
}

/// The table by name, for the plant table (motor_tau ≥ 0, 0 = ideal motors).
std::vector<NumberRef> ParameterRefs(QuadParams& p);

/// Body thrust and torques from rotor speeds, eq. 6.2 with D14.
struct Wrench {
  double thrust_n;     ///< u1 = b ΣΩ²
  double roll_n;       ///< u2 = b(Ω2² − Ω4²); the torque is l·u2
  double pitch_n;      ///< u3 = b(Ω3² − Ω1²); the torque is l·u3
  double yaw_nm;       ///< u4 = d(Ω1² − Ω2² + Ω3² − Ω4²)
};
Wrench Mix(std::span<const double> rotor_speeds_radps, const QuadParams& p) noexcept;
/// The inverse mixing of docs/models.md §3.3: rotor speeds for a wrench, each Ω² clipped to
/// [0, Ω_max²] before the square root. Returns true if some rotor was clipped (the wrench is then
/// not achieved: what a controller's anti-windup needs to know). Realtime-safe.
bool InverseMix(const Wrench& wrench, std::span<double> rotor_speeds_radps, const QuadParams& p) noexcept;
/// Ω_h = sqrt(m g / (4 b)): 491.4 rad/s with Table 6.1.
double HoverSpeed(const QuadParams& p) noexcept;

/// Eq. 6.1 (docs/models.md §3.2) for a state and parameter values of type T (double for the
/// simulator, a Ceres Jet for `rotorlab identify`); inputs and disturbances are data, `d` may be
/// null. Whether the lag and the ground are on and the speed limit come from `p`, the numbers from
/// `c`. Realtime-safe.
template <typename T>
void DerivativeQuadOf(const T* x, const double* u, const double* d, T* xdot, const QuadParams& p, const QuadCoefficients<T>& c,
                      Evaluation mode) noexcept {
  using std::cos;
  using std::sin;
  const double max_speed = mode.saturate_inputs ? p.max_speed_radps : std::numeric_limits<double>::infinity();
  const double min_speed = mode.saturate_inputs ? 0.0 : -std::numeric_limits<double>::infinity();
  const bool lag = p.motor_tau_s > 0.0;
  std::array<T, kNumRotors> speed;
  std::array<T, kNumRotors> square;
  for (size_t i = 0; i < kNumRotors; ++i) {
    const double command = std::clamp(u[i], min_speed, max_speed);
    speed[i] = lag ? x[kW1 + i] : T(command);
    xdot[kW1 + i] = lag ? (command - x[kW1 + i]) / c[kMotorTau] : T(0.0);
    square[i] = speed[i] * speed[i];
  }
  // Eq. 6.2 with D14 (as Mix).
  const T thrust_n = c[kThrustCoeff] * (square[0] + square[1] + square[2] + square[3]);
  const T roll_n = c[kThrustCoeff] * (square[1] - square[3]);
  const T pitch_n = c[kThrustCoeff] * (square[2] - square[0]);
  const T yaw_nm = c[kDragCoeff] * (square[0] - square[1] + square[2] - square[3]);
  const T net_rotor_speed = speed[1] + speed[3] - speed[0] - speed[2];  // Ω_r, eq. 6.2e
  const T& roll = x[kRoll];
  const T& pitch = x[kPitch];
  const T& yaw = x[kYaw];
  const T& roll_rate = x[kRollRate];
  const T& pitch_rate = x[kPitchRate];
  const T& yaw_rate = x[kYawRate];
  const T c_roll = cos(roll), s_roll = sin(roll), c_pitch = cos(pitch), s_pitch = sin(pitch);
  const T c_yaw = cos(yaw), s_yaw = sin(yaw);
  const T thrust_accel = thrust_n / c[kMass];

  for (size_t i = 0; i < 6; ++i) xdot[i] = x[kXRate + i];
  xdot[kXRate] = (c_roll * s_pitch * c_yaw + s_roll * s_yaw) * thrust_accel;  // 6.1a
  xdot[kYRate] = (c_roll * s_pitch * s_yaw - s_roll * c_yaw) * thrust_accel;  // 6.1b
  xdot[kZRate] = -c[kGravity] + c_roll * c_pitch * thrust_accel;              // 6.1c
  if (p.ground && x[kZ] < T(0.0)) {
    // Unilateral contact: the floor pushes, never pulls.
    const T push = -c[kGroundStiffness] * x[kZ] - c[kGroundDamping] * x[kZRate];
    if (push > T(0.0)) xdot[kZRate] += push / c[kMass];
  }
  const double roll_torque = d != nullptr ? d[0] : 0.0;
  const double pitch_torque = d != nullptr ? d[1] : 0.0;
  const double yaw_torque = d != nullptr ? d[2] : 0.0;
  xdot[kRollRate] = ((c[kIy] - c[kIz]) / c[kIx]) * pitch_rate * yaw_rate - (c[kRotorInertia] / c[kIx]) * pitch_rate * net_rotor_speed +
                    (c[kArm] * roll_n + roll_torque) / c[kIx];
  xdot[kPitchRate] = ((c[kIz] - c[kIx]) / c[kIy]) * roll_rate * yaw_rate + (c[kRotorInertia] / c[kIy]) * roll_rate * net_rotor_speed +
                     (c[kArm] * pitch_n + pitch_torque) / c[kIy];
  xdot[kYawRate] = ((c[kIx] - c[kIy]) / c[kIz]) * pitch_rate * roll_rate + (yaw_nm + yaw_torque) / c[kIz];
}

/// Eq. 6.1; d may be empty. Realtime-safe.
void DerivativeQuad(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                    const QuadParams& p, Evaluation mode = kSimulation) noexcept;

class Quadrotor final : public NamedPlant<Quadrotor> {
 public:
  explicit Quadrotor(const QuadParams& params = {}) noexcept : params_(params) {}

  [[nodiscard]] std::string_view name() const noexcept override { return "quadrotor"; }
  [[nodiscard]] std::string_view description() const noexcept override {
    return "quadrotor, OS4-type model (thesis 6.1-6.2, Table 6.1, docs/models.md 3)";
  }
  [[nodiscard]] std::string_view input_unit() const noexcept override { return "rad/s"; }
  void Evaluate(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                Evaluation mode) const noexcept override {
    DerivativeQuad(x, u, d, xdot, params_, mode);
  }
  void Output(std::span<const double> x, std::span<double> y) const noexcept override {
    for (size_t i = 0; i < kNumOutputs; ++i) y[i] = x[i];
  }
  [[nodiscard]] double input_min(size_t) const noexcept override { return 0.0; }
  [[nodiscard]] double input_max(size_t) const noexcept override { return params_.max_speed_radps; }
  void SafeInput(std::span<double> u) const noexcept override {
    for (double& v : u) v = 0.0;  // motors off
  }
  /// On the floor (the contact spring's equilibrium) with the rotors stopped.
  void RestState(std::span<double> x) const noexcept override;
  void PlaceAt(std::span<const double> y, std::span<double> x) const noexcept override;
  [[nodiscard]] std::string_view trim_coordinate() const noexcept override { return "altitude"; }
  /// Hover at altitude z* ≥ 0 [m], level, all rotors at Ω_h.
  Status<TrimError> Trim(double coordinate, std::span<double> x, std::span<double> u) const noexcept override;
  [[nodiscard]] const QuadParams& params() const noexcept { return params_; }

  static constexpr std::array<std::string_view, kNumStates> kStateNames{
      "x", "y", "z", "roll", "pitch", "yaw", "x_rate", "y_rate", "z_rate", "roll_rate", "pitch_rate", "yaw_rate", "w1", "w2", "w3", "w4"};
  static constexpr std::array<std::string_view, kNumRotors> kInputNames{"w1", "w2", "w3", "w4"};
  static constexpr std::array<std::string_view, kNumOutputs> kOutputNames{"x", "y", "z", "roll", "pitch", "yaw"};
  static constexpr std::array<std::string_view, kNumOutputs> kOutputUnits{"m", "m", "m", "rad", "rad", "rad"};
  static constexpr std::array<std::string_view, 3> kDisturbanceNames{"roll_torque_nm", "pitch_torque_nm", "yaw_torque_nm"};

 private:
  QuadParams params_;
};

}  // namespace rotorlab::plants::quadrotor
