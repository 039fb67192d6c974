#include "flc_law.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rotorlab::laws {
namespace {
constexpr size_t kAz = 0, kEl = 1;      // outputs
constexpr size_t kMain = 0, kTail = 1;  // inputs
}  // namespace

FlcLaw::FlcLaw(const FlcConfig& config) : config_(config) {
  for (const FlcScaling* s : {&config.elevation, &config.azimuth}) {
    if (!(s->ke > 0 && s->kd >= 0 && std::isfinite(s->ku))) throw std::invalid_argument("flc: scalings need ke > 0, kd >= 0 and a finite ku");
  }
  if (!(config.derivative_tau_s > 0)) throw std::invalid_argument("flc: derivative_tau must be > 0");
  if (!(config.filter_el_s >= 0 && config.filter_az_s >= 0)) throw std::invalid_argument("flc: filter_el and filter_az must be >= 0");
  el_.measurement = control::LeadLag(0.0, config.filter_el_s);
  az_.measurement = control::LeadLag(0.0, config.filter_az_s);
  if (config.type2) it2_.emplace(config.partition, config.rules, config.footprint, config.reduction);
  else t1_.emplace(config.partition, config.rules);
}

double FlcLaw::Surface(double e, double de) const noexcept { return t1_ ? t1_->Evaluate(e, de) : it2_->Evaluate(e, de).y; }

void FlcLaw::Memberships(double x, std::array<double, control::kFuzzyTerms>& lower, std::array<double, control::kFuzzyTerms>& upper) const noexcept {
  if (t1_) {
    lower = upper = t1_->Memberships(x);
  } else {
    it2_->Memberships(x, lower, upper);
  }
}

void FlcLaw::Activate(const std::array<double, 2>& y, const std::array<double, 2>& r, const std::array<double, 2>& u_last) noexcept {
  // The first Update primes the differentiators on the error then (no derivative kick) and
  // computes the offset that makes its output equal u_last.
  for (Axis* a : {&az_, &el_}) a->primed = false;
  az_.u = u_last[kTail];
  el_.u = u_last[kMain];
  az_.offset = u_last[kTail];  // provisional: replaced by the first Update
  el_.offset = u_last[kMain];
  (void)y;
  (void)r;
}

double FlcLaw::AxisOutput(Axis& axis, const FlcScaling& s, double reference, double measured, double feedforward, size_t input, double dt_s) noexcept {
  const bool first = !axis.primed;
  if (first) axis.measurement.Reset(measured);
  const double error = reference - (axis.measurement.t_lag_s() > 0.0 ? axis.measurement.Update(measured, dt_s) : measured);
  if (first) axis.filtered_error = error;
  // Filtered differentiator: ė = (e − x)/τ, x the low-passed e.
  const double de = (error - axis.filtered_error) / config_.derivative_tau_s;
  axis.filtered_error += (1.0 - std::exp(-dt_s / config_.derivative_tau_s)) * (error - axis.filtered_error);
  const double y_norm = Surface(s.ke * error, s.kd * de);
  const double lo = config_.u_min[input], hi = config_.u_max[input];
  double u;
  if (config_.incremental) {
    axis.u = std::clamp(axis.u + s.ku * y_norm * dt_s, lo, hi);  // clamped: no windup
    u = axis.u;
  } else {
    const double raw = feedforward + s.ku * y_norm;
    if (first) axis.offset = axis.offset - raw;  // u_last − raw: the first output is the last command
    else axis.offset *= std::exp(-dt_s / config_.bumpless_tau_s);
    u = std::clamp(raw + axis.offset, lo, hi);
  }
  axis.primed = true;
  return u;
}

std::array<double, 2> FlcLaw::Update(const std::array<double, 2>& y, const std::array<double, 2>& r, double dt_s) noexcept {
  if (r[kEl] != trim_for_el_rad_) {
    trim_for_el_rad_ = r[kEl];
    // Above the reachable elevation the feedforward is full drive and the FLC saturates.
    feedforward_main_ = config_.trim_feedforward ? plants::trms::MainTrimInput(r[kEl], config_.plant).value_or(config_.plant.input_limit) : 0.0;
  }
  std::array<double, 2> u{};
  u[kMain] = AxisOutput(el_, config_.elevation, r[kEl], y[kEl], feedforward_main_, kMain, dt_s);
  u[kTail] = AxisOutput(az_, config_.azimuth, r[kAz], y[kAz], 0.0, kTail, dt_s);
  return u;
}

}  // namespace rotorlab::laws
