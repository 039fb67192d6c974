// Lockstep reproducibility on the real stack (issue 3's "done when"): rotorlab-sim and rotorlabd
// in lockstep over iceoryx (the ctest fixture's RouDi), 60 s of TRMS time at 1 kHz with noisy,
// quantised encoders. Two runs with the same seed must write byte-identical simulator logs; a run
// with another seed must differ (so the comparison can fail). Prints the lockstep speed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "child_process.hpp"

using rotorlab::testing::ChildProcess;

namespace {
constexpr int kDomain = 42;
constexpr double kDurationS = 60.0;
const std::string kBin = ROTORLAB_BIN_DIR;

struct LockstepRun {
  std::string log;  // the simulator's CSV, whole
  std::string summary;
  double wall_s;
};

LockstepRun RunOnce(const std::string& dir, const std::string& config, const std::string& tag, const std::string& seed) {
  const std::string log = dir + "/" + tag + ".csv";
  ChildProcess daemon({kBin + "/rotorlabd", "--config", config}, dir + "/" + tag + "-daemon.out", dir + "/" + tag + "-daemon.err");
  const auto t0 = std::chrono::steady_clock::now();
  ChildProcess sim({kBin + "/rotorlab-sim", "--config", config, "--duration", std::to_string(kDurationS), "--seed", seed, "--log", log},
                   dir + "/" + tag + "-sim.out", dir + "/" + tag + "-sim.err");
  const auto sim_rc = sim.WaitFor(180.0);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(sim_rc, 0) << sim.Stderr();
  EXPECT_TRUE(daemon.running()) << daemon.Stderr();
  daemon.Signal(SIGTERM);
  EXPECT_EQ(daemon.WaitFor(5.0), 0) << daemon.Stderr();
  std::ifstream in(log, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return {text.str(), sim.Stdout(), wall_s};
}

}  // namespace

TEST(Lockstep, SameSeedGivesIdenticalLogsAndAnotherSeedDoesNot) {
  const std::string dir = rotorlab::testing::MakeScratchDir("lockstep");
  const std::string rig = "it-lockstep-" + std::to_string(getpid());
  const std::string config = rotorlab::testing::WriteVariant(std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-lockstep.toml", dir + "/rig.toml",
                                                             {{"name = \"trms-lockstep\"", "name = \"" + rig + "\""},
                                                              {"domain = 0", "domain = " + std::to_string(kDomain)}});
  const LockstepRun first = RunOnce(dir, config, "first", "11");
  const LockstepRun second = RunOnce(dir, config, "second", "11");
  const LockstepRun other = RunOnce(dir, config, "other", "12");

  // Every period was answered: 60 000 commands, 60 001 samples, one CSV row each plus the header.
  EXPECT_NE(first.summary.find("\"mode\":\"lockstep\""), std::string::npos) << first.summary;
  EXPECT_NE(first.summary.find("\"commands\":60000"), std::string::npos) << first.summary;
  EXPECT_EQ(std::count(first.log.begin(), first.log.end(), '\n'), 60002);
  EXPECT_TRUE(first.log == second.log) << "two lockstep runs with seed 11 differ (" << dir << "/first.csv, second.csv)";
  EXPECT_FALSE(first.log == other.log) << "seeds 11 and 12 gave the same run: the noise is not seeded";

  // The rig did its job: the last row's elevation state is at the configured setpoint.
  const std::string last = first.log.substr(first.log.rfind('\n', first.log.size() - 2) + 1);
  std::vector<double> fields;
  std::stringstream row(last);
  for (std::string cell; std::getline(row, cell, ',');) fields.push_back(std::stod(cell));
  // t, seq, lost, y_az, y_el, u_main, u_tail, d_az, d_el, x_az, x_el, ...
  ASSERT_GE(fields.size(), 11u);
  EXPECT_NEAR(fields[9], 0.2, 0.01);
  EXPECT_NEAR(fields[10], 0.3, 0.01);

  std::printf("lockstep: %.0f s of TRMS time at 1 kHz in %.2f / %.2f / %.2f s wall = %.1fx real time (mean)\n", kDurationS, first.wall_s,
              second.wall_s, other.wall_s, 3 * kDurationS / (first.wall_s + second.wall_s + other.wall_s));
}
