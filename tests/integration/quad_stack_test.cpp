// The quadrotor under quad_pid on the real stack (issue 6): config/quad-pid.toml in lockstep at
// 200 Hz from the floor to 0.4 m, with the 15 Hz sonar altitude, read from the simulator's log.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <fstream>
#include <sstream>

#include "child_process.hpp"

using rotorlab::testing::ChildProcess;

TEST(QuadStack, ClimbsToTheReferenceAltitudeInLockstep) {
  const std::string bin = ROTORLAB_BIN_DIR;
  const std::string dir = rotorlab::testing::MakeScratchDir("quad-stack");
  const std::string config = rotorlab::testing::WriteVariant(std::string(ROTORLAB_SOURCE_DIR) + "/config/quad-pid.toml", dir + "/rig.toml",
                                                             {{"name = \"quad\"", "name = \"it-quad-" + std::to_string(getpid()) + "\""},
                                                              {"domain = 0", "domain = 53"},
                                                              {"timing = \"timer\"", "timing = \"lockstep\""},
                                                              {"[sim]\nrate_hz = 1000.0", "[sim]\nmode = \"lockstep\"\nrate_hz = 200.0"}});
  ChildProcess daemon({bin + "/rotorlabd", "--config", config}, dir + "/daemon.out", dir + "/daemon.err");
  ChildProcess sim({bin + "/rotorlab-sim", "--config", config, "--duration", "40", "--log", dir + "/sim.csv"}, dir + "/sim.out", dir + "/sim.err");
  ASSERT_EQ(sim.WaitFor(120.0), 0) << sim.Stderr() << daemon.Stderr();
  daemon.Signal(SIGTERM);
  EXPECT_EQ(daemon.WaitFor(5.0), 0) << daemon.Stderr();
  std::ifstream in(dir + "/sim.csv");
  std::string line;
  std::getline(in, line);  // t_s,seq,lost,y_x,y_y,y_z,y_roll,y_pitch,y_yaw,u_w1..u_w4,d_*(3),x_x,x_y,x_z,...
  double peak = -1, settle = 0, z = 0, roll = 0;
  size_t distinct_sonar = 0;
  double last_sonar = -1e9;
  while (std::getline(in, line)) {
    std::vector<double> f;
    std::stringstream s(line);
    for (std::string c; std::getline(s, c, ',');) f.push_back(std::stod(c));
    z = f[18];  // true altitude x_z
    roll = f[6];
    peak = std::max(peak, z);
    if (std::abs(z - 0.4) > 0.008) settle = f[0];
    if (f[5] != last_sonar) ++distinct_sonar, last_sonar = f[5];
  }
  std::printf("quadrotor on the stack: peak %.3f m, within 2 %% of 0.4 m after %.1f s, final %.4f m; %zu distinct sonar readings in 40 s\n", peak,
              settle, z, distinct_sonar);
  EXPECT_NEAR(z, 0.4, 0.01);
  EXPECT_NEAR(roll, 0.0, 0.01);
  EXPECT_LT(settle, 38.0);
  EXPECT_NEAR(static_cast<double>(distinct_sonar), 40 * 15, 60);  // the 15 Hz sonar, held in between
}
