#include "rotorlab/plants/trms.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "model_terms.hpp"

namespace rotorlab::plants::trms {
void UseS1Parameters(TbParams& p) noexcept {
  p.k_h = 0.0095;
  p.k_v = 0.00545;
  p.j_tr_kgm2 = 1.6543e-5;
  p.j_mr_kgm2 = 2.65e-5;
}

std::vector<NumberRef> ParameterRefs(TbParams& p) {
  std::vector<NumberRef> refs;
  for (const TbParamField& f : kTbFields) refs.push_back({f.name, f.unit, &(p.*f.member)});
  return refs;
}

Result<double, TrimError> MainTrimInput(double elevation_rad, const TbParams& p) noexcept {
  const double needed = p.gravity_mps2 * (p.gravity_cos_kgm * std::cos(elevation_rad) + p.gravity_sin_kgm * std::sin(elevation_rad));
  auto excess = [&](double drive) { return p.l_m_m * p.s_f * MainRotor(drive, p).thrust - needed; };
  // The fits are non-monotone far from the origin (docs/models.md §1.1, D4), so search only the half of
  // the drive range whose thrust has the needed sign; there the thrust increases with the drive.
  double lo = needed >= 0.0 ? 0.0 : -p.input_limit;
  double hi = needed >= 0.0 ? p.input_limit : 0.0;
  if (excess(lo) > 0.0 || excess(hi) < 0.0) return MakeErr(TrimError::kUnreachable);
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (excess(mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double RestElevation(const TbParams& p) noexcept { return std::atan2(-p.gravity_cos_kgm, p.gravity_sin_kgm); }

Status<TrimError> TrmsTB::Trim(double coordinate, std::span<double> x, std::span<double> u) const noexcept {
  const double elevation_rad = coordinate - params_.elevation_offset_rad;
  if (!(std::abs(elevation_rad) < 1.5707963267948966)) return MakeErr(TrimError::kOutOfRange);
  const auto main = MainTrimInput(elevation_rad, params_);
  if (!main.ok()) return MakeErr(main.error());
  for (double& v : x) v = 0.0;
  x[kEl] = elevation_rad;
  x[kMainDrive] = main.value();  // T-B has no static reaction torque: the tail input is 0
  u[kMain] = main.value();
  u[kTail] = 0.0;
  return {};
}

}  // namespace rotorlab::plants::trms
