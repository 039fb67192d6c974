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

#include <array>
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
