#include "rotorlab/plants/quadrotor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rotorlab::plants::quadrotor {

std::vector<NumberRef> ParameterRefs(QuadParams& p) {
  std::vector<NumberRef> refs;
  for (const auto& f : kQuadFields) refs.push_back({f.name, f.unit, &(p.*f.member)});
  refs[kMotorTau].min = 0.0;  // 0 = ideal motors
  return refs;
}

Wrench Mix(std::span<const double> w, const QuadParams& p) noexcept {
  const double s1 = w[0] * w[0], s2 = w[1] * w[1], s3 = w[2] * w[2], s4 = w[3] * w[3];
  return {p.thrust_coeff * (s1 + s2 + s3 + s4), p.thrust_coeff * (s2 - s4), p.thrust_coeff * (s3 - s1), p.drag_coeff * (s1 - s2 + s3 - s4)};
}

bool InverseMix(const Wrench& wr, std::span<double> w, const QuadParams& p) noexcept {
  const double b = p.thrust_coeff, d = p.drag_coeff;
  const double base = wr.thrust_n / (4.0 * b);
  const std::array<double, kNumRotors> squares{base - wr.pitch_n / (2.0 * b) + wr.yaw_nm / (4.0 * d),
                                               base + wr.roll_n / (2.0 * b) - wr.yaw_nm / (4.0 * d),
                                               base + wr.pitch_n / (2.0 * b) + wr.yaw_nm / (4.0 * d),
                                               base - wr.roll_n / (2.0 * b) - wr.yaw_nm / (4.0 * d)};
  const double max_square = p.max_speed_radps * p.max_speed_radps;
  bool clipped = false;
  for (size_t i = 0; i < kNumRotors; ++i) {
    const double sq = std::clamp(squares[i], 0.0, max_square);
    clipped = clipped || sq != squares[i];
    w[i] = std::sqrt(sq);
  }
  return clipped;
}

double HoverSpeed(const QuadParams& p) noexcept { return std::sqrt(p.mass_kg * p.gravity_mps2 / (4.0 * p.thrust_coeff)); }

void DerivativeQuad(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                    const QuadParams& p, Evaluation mode) noexcept {
  DerivativeQuadOf(x.data(), u.data(), d.size() >= 3 ? d.data() : nullptr, xdot.data(), p, CoefficientsOf<double>(p), mode);
}

void Quadrotor::RestState(std::span<double> x) const noexcept {
  for (double& v : x) v = 0.0;
  if (params_.ground) x[kZ] = -params_.mass_kg * params_.gravity_mps2 / params_.ground_stiffness_npm;
}

void Quadrotor::PlaceAt(std::span<const double> y, std::span<double> x) const noexcept {
  // The outputs are the pose (x, y, z, roll, pitch, yaw), in the order of the first six states.
  static_assert(kXOut == 0 && kYawOut == 5 && kX == 0 && kYaw == 5 && kXRate == 6 && kYawRate == 11);
  double now[kNumOutputs] = {};
  Output(x, now);
  for (size_t i = 0; i < kNumOutputs; ++i) {
    x[kX + i] += y[kXOut + i] - now[i];
    x[kXRate + i] = 0.0;
  }
}

Status<TrimError> Quadrotor::Trim(double coordinate, std::span<double> x, std::span<double> u) const noexcept {
  if (!(coordinate >= 0.0 && std::isfinite(coordinate))) return MakeErr(TrimError::kOutOfRange);
  const double hover = HoverSpeed(params_);
  if (hover > params_.max_speed_radps) return MakeErr(TrimError::kUnreachable);
  for (double& v : x) v = 0.0;
  x[kZ] = coordinate;
  for (size_t i = 0; i < kNumRotors; ++i) x[kW1 + i] = u[i] = hover;
  return {};
}

}  // namespace rotorlab::plants::quadrotor
