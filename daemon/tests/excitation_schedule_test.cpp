// The [[excitation]] entries on the cycle (excitation_schedule.hpp): added to the controller's
// output on their input only, from their first cycle for their duration; open loop around the
// given trim, or around the controller's output on the first excited cycle, held.
#include "rotorlab/daemon/excitation_schedule.hpp"

#include <gtest/gtest.h>

#include <array>

using rotorlab::config::ExcitationConfig;
using rotorlab::control::ExcitationKind;
using rotorlab::daemon::ExcitationSchedule;

namespace {
constexpr std::array<std::string_view, 2> kInputs{"main", "tail"};

ExcitationConfig Prbs(const char* channel, double t_s, double duration_s) {
  ExcitationConfig e;
  e.channel = channel;
  e.signal.kind = ExcitationKind::kPrbs;
  e.signal.amplitude = 0.1;
  e.signal.duration_s = duration_s;
  e.signal.band_hi_hz = 20.0;
  e.t_s = t_s;
  return e;
}
}  // namespace

TEST(ExcitationSchedule, AddsToItsInputFromItsFirstCycleForItsDuration) {
  ExcitationSchedule x({Prbs("tail", 0.5, 0.25)}, kInputs, 100.0);  // cycles 51..75
  for (uint64_t cycle = 1; cycle <= 100; ++cycle) {
    double u[2] = {0.3, -0.2};
    const bool active = x.Apply(cycle, u);
    EXPECT_EQ(active, cycle >= 51 && cycle < 76) << cycle;
    EXPECT_EQ(u[0], 0.3) << "the other input is untouched";
    if (active) {
      EXPECT_NEAR(std::abs(u[1] + 0.2), 0.1, 1e-12) << cycle;
    } else {
      EXPECT_EQ(u[1], -0.2);
    }
  }
}

TEST(ExcitationSchedule, OpenLoopIsAroundTheTrimOrTheHeldOutput) {
  ExcitationConfig given = Prbs("main", 0.0, 1.0);
  given.open_loop = true;
  given.trim = 0.5;
  ExcitationConfig held = Prbs("tail", 0.0, 1.0);
  held.open_loop = true;
  ExcitationSchedule x({given, held}, kInputs, 100.0);
  for (uint64_t cycle = 1; cycle <= 50; ++cycle) {
    double u[2] = {0.01 * static_cast<double>(cycle), cycle == 1 ? 0.25 : -0.9};  // the controller's output moves
    ASSERT_TRUE(x.Apply(cycle, u));
    EXPECT_NEAR(std::abs(u[0] - 0.5), 0.1, 1e-12) << "around the given trim, whatever the controller says";
    EXPECT_NEAR(std::abs(u[1] - 0.25), 0.1, 1e-12) << "around the output of the first excited cycle";
  }
}

TEST(ExcitationSchedule, RefusesAnUnknownInput) {
  EXPECT_THROW(ExcitationSchedule({Prbs("rotor", 0, 1)}, kInputs, 100.0), std::invalid_argument);
}
