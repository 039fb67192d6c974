// The ch. 5 fuzzy laws on the nonlinear T-B plant at 100 Hz (docs/models.md §5.2's prototype: an
// azimuth step of 0.5 rad settles within ±0.025 rad in ≈ 4.8 s with negligible overshoot), the
// bumpless start, and an Update that neither allocates nor locks.
#include "flc_law.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "malloc_guard.hpp"
#include "rotorlab/control/integrators.hpp"
#include "rotorlab/plants/trms.hpp"

using rotorlab::laws::FlcConfig;
using rotorlab::laws::FlcLaw;
namespace tb = rotorlab::plants::trms;

namespace {

struct LoopRun {
  double settle_az_s = 0, settle_el_s = 0, peak_az = -1e9, peak_el = -1e9, final_az = 0, final_el = 0, iae_el = 0;
};

// The law at 100 Hz (ZOH) on the plant, integrated with RK4 at 1 ms, from horizontal rest.
LoopRun Simulate(bool type2, std::array<double, 2> r, double seconds, double scale_k_v = 1.0) {
  FlcConfig c;
  c.type2 = type2;
  FlcLaw law(c);
  tb::TbParams p;
  p.k_v *= scale_k_v;
  const tb::TrmsTB plant(p);
  std::array<double, 6> x{};
  auto f = [&plant](std::span<const double> xv, std::span<const double> uv, std::span<double> xdot) noexcept { plant.Derivative(xv, uv, xdot); };
  law.Activate({0, 0}, r, {0, 0});
  LoopRun run;
  std::array<double, 2> u{};
  for (int k = 0; k < static_cast<int>(seconds * 1000); ++k) {
    const double t = 1e-3 * k;
    if (k % 10 == 0) u = law.Update({x[0], x[1]}, r, 0.01);
    if (std::abs(x[0] - r[0]) > 0.025) run.settle_az_s = t;
    if (std::abs(x[1] - r[1]) > 0.025) run.settle_el_s = t;
    run.peak_az = std::max(run.peak_az, x[0]);
    run.peak_el = std::max(run.peak_el, x[1]);
    run.iae_el += 1e-3 * std::abs(r[1] - x[1]);
    rotorlab::control::Rk4Step(f, std::span<double>(x), std::span<const double>(u), 1e-3);
  }
  run.final_az = x[0];
  run.final_el = x[1];
  return run;
}

}  // namespace

TEST(Flc, AzimuthStepSettlesLikeThePrototype) {
  for (bool type2 : {false, true}) {
    const LoopRun run = Simulate(type2, {0.5, 0.0}, 30.0);
    std::printf("%s azimuth 0.5 rad: within 0.025 after %.2f s (prototype ~4.8 s), peak %.3f rad, el held at %.3f rad\n", type2 ? "IT2" : "T1",
                run.settle_az_s, run.peak_az, run.final_el);
    EXPECT_LT(run.settle_az_s, 10.0);
    EXPECT_LT(run.peak_az, 0.6);
    EXPECT_NEAR(run.final_az, 0.5, 0.025);
    EXPECT_NEAR(run.final_el, 0.0, 0.05);
  }
}

TEST(Flc, ElevationStepReportsBothTypes) {
  // docs/models.md §5.2: slow and oscillatory, IT2 better than T1 in peak and IAE. Asserted: both
  // stay bounded and end near the reference; the comparison is printed (docs/results.md).
  const LoopRun t1 = Simulate(false, {0.0, 0.5}, 40.0), it2 = Simulate(true, {0.0, 0.5}, 40.0);
  std::printf("elevation 0.5 rad: T1 peak %.3f IAE %.3f final %.3f; IT2 peak %.3f IAE %.3f final %.3f\n", t1.peak_el, t1.iae_el, t1.final_el,
              it2.peak_el, it2.iae_el, it2.final_el);
  for (const LoopRun* r : {&t1, &it2}) {
    EXPECT_LT(r->peak_el, 1.2);
    EXPECT_NEAR(r->final_el, 0.5, 0.15);
  }
}

TEST(Flc, BumplessStartAndNoAllocation) {
  for (bool type2 : {false, true}) {
    FlcConfig c;
    c.type2 = type2;
    FlcLaw law(c);
    law.Activate({0.1, 0.2}, {0.3, 0.4}, {0.7, -0.2});
    pthread_setname_np(pthread_self(), "flc-test");
    rotorlab::testing::ArmMallocGuard("flc-test");
    const auto u = law.Update({0.1, 0.2}, {0.3, 0.4}, 0.01);
    for (int k = 0; k < 1000; ++k) (void)law.Update({0.1 + 1e-4 * k, 0.2}, {0.3, 0.4 + 1e-4 * k}, 0.01);
    const auto counts = rotorlab::testing::DisarmMallocGuard();
    EXPECT_NEAR(u[0], 0.7, 1e-12);
    EXPECT_NEAR(u[1], -0.2, 1e-12);
    rotorlab::testing::ExpectNoAllocationsOrLocks(counts, type2 ? "IT2 FlcLaw::Update" : "T1 FlcLaw::Update");
  }
}

TEST(Flc, IncrementalFormIntegratesWithinTheLimits) {
  FlcConfig c;
  c.incremental = true;
  FlcLaw law(c);
  law.Activate({0, 0}, {0, 0}, {0.9, 0.0});
  std::array<double, 2> u{};
  for (int k = 0; k < 1000; ++k) u = law.Update({0, 0}, {0, 1.0}, 0.01);  // a large el error for 10 s
  EXPECT_DOUBLE_EQ(u[0], 1.0);  // clamped at the limit
  for (int k = 0; k < 10; ++k) u = law.Update({0, 2.0}, {0, 1.0}, 0.01);
  EXPECT_LT(u[0], 1.0);  // and leaves it at once when the error turns: no windup
}

// The measurement low-passes (filter_el, filter_az): one encoder count (2π/4096 rad) on each
// output at a steady setpoint reaches the drives spread over several updates, not as one kick.
TEST(Flc, TheMeasurementFiltersSpreadAnEncoderCountOverUpdates) {
  constexpr double kCount = 2.0 * M_PI / 4096.0;
  auto largest_step = [](double filter_el_s, double filter_az_s) {
    FlcConfig c;
    c.filter_el_s = filter_el_s;
    c.filter_az_s = filter_az_s;
    FlcLaw law(c);
    const std::array<double, 2> r{0.1, 0.2};
    law.Activate({0.1, 0.2}, r, {0.0, 0.0});
    std::array<double, 2> last = law.Update({0.1, 0.2}, r, 0.01);
    for (int k = 0; k < 200; ++k) last = law.Update({0.1, 0.2}, r, 0.01);  // the bumpless offset decays
    double largest = 0.0;
    for (int k = 0; k < 100; ++k) {
      const auto u = law.Update({0.1 + kCount, 0.2 + kCount}, r, 0.01);
      largest = std::max({largest, std::abs(u[0] - last[0]), std::abs(u[1] - last[1])});
      last = u;
    }
    return largest;
  };
  const FlcConfig defaults;
  const double raw = largest_step(0.0, 0.0), filtered = largest_step(defaults.filter_el_s, defaults.filter_az_s);
  std::printf("one count on both outputs: largest |du| per update %.5f unfiltered, %.5f with the default filters\n", raw, filtered);
  EXPECT_GT(raw, 0.0);
  EXPECT_LT(filtered, 0.5 * raw);
}
