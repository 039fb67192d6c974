// The LQG plugin on the real stack (issue 6): config/trms-lqg.toml in lockstep (rotorlab-sim and
// rotorlabd over iceoryx), from rest to the thesis' (0.5, 0.5) of Fig. 3.1; and `rotorlab design`
// printing exactly the documented keys.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <fstream>
#include <sstream>

#include "child_process.hpp"

using rotorlab::testing::ChildProcess;

namespace {
constexpr int kDomain = 52;
const std::string kBin = ROTORLAB_BIN_DIR;
}  // namespace

TEST(LqgStack, DesignReportHasTheDocumentedKeys) {
  const std::string dir = rotorlab::testing::MakeScratchDir("lqg-design");
  const auto [rc, out] = rotorlab::testing::RunCapture(
      {kBin + "/rotorlab", "design", std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-lqg.toml", "--controller", "lqg", "--json"}, dir + "/d", 30.0);
  ASSERT_EQ(rc, 0) << ChildProcess::ReadFile(dir + "/d.err");
  size_t at = 0;
  for (const char* key : {"{\"A\":[[", ",\"B\":[[", ",\"C\":[[", ",\"Q\":[[", ",\"R\":[[", ",\"W\":[[", ",\"N\":[[", ",\"K\":[[", ",\"L\":[[",
                          ",\"closed_loop_poles\":[["}) {
    const auto pos = out.find(key, at);
    ASSERT_NE(pos, std::string::npos) << key << " in " << out;
    at = pos;
  }
  EXPECT_EQ(out.substr(out.size() - 4), "]]}\n") << out;
  const auto [rc_pid, pid] = rotorlab::testing::RunCapture(
      {kBin + "/rotorlab", "design", std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-lqg.toml", "--controller", "pid", "--json"}, dir + "/p", 30.0);
  EXPECT_EQ(rc_pid, 0);
  EXPECT_EQ(pid.rfind("{\"gains\":{\"az\":{\"kp\":1.5,", 0), 0u) << pid;
  EXPECT_NE(pid.find("\"limits\":{\"u_min\":[-1,-1],\"u_max\":[1,1]}"), std::string::npos) << pid;
}

TEST(LqgStack, TracksTheThesisStepInLockstep) {
  const std::string dir = rotorlab::testing::MakeScratchDir("lqg-stack");
  const std::string config = rotorlab::testing::WriteVariant(std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-lqg.toml", dir + "/rig.toml",
                                                             {{"name = \"trms\"", "name = \"it-lqg-" + std::to_string(getpid()) + "\""},
                                                              {"domain = 0", "domain = " + std::to_string(kDomain)},
                                                              {"timing = \"timer\"", "timing = \"lockstep\""},
                                                              {"[sim]\n", "[sim]\nmode = \"lockstep\"\n"}});
  ChildProcess daemon({kBin + "/rotorlabd", "--config", config}, dir + "/daemon.out", dir + "/daemon.err");
  ChildProcess sim({kBin + "/rotorlab-sim", "--config", config, "--duration", "60", "--log", dir + "/sim.csv"}, dir + "/sim.out", dir + "/sim.err");
  ASSERT_EQ(sim.WaitFor(120.0), 0) << sim.Stderr() << daemon.Stderr();
  daemon.Signal(SIGTERM);
  EXPECT_EQ(daemon.WaitFor(5.0), 0) << daemon.Stderr();
  std::ifstream in(dir + "/sim.csv");
  std::string line, last;
  double settle_az = 0, settle_el = 0;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> f;
    std::stringstream s(line);
    for (std::string c; std::getline(s, c, ',');) f.push_back(std::stod(c));
    if (std::abs(f[3] - 0.5) > 0.025) settle_az = f[0];
    if (std::abs(f[4] - 0.5) > 0.025) settle_el = f[0];
    last = line;
  }
  std::vector<double> f;
  std::stringstream s(last);
  for (std::string c; std::getline(s, c, ',');) f.push_back(std::stod(c));
  std::printf("LQG on the stack to (0.5, 0.5) from rest: az within 0.025 rad after %.1f s, el after %.1f s; final u (%.3f, %.3f)\n", settle_az,
              settle_el, f[5], f[6]);
  EXPECT_NEAR(f[3], 0.5, 0.01);  // y_az
  EXPECT_NEAR(f[4], 0.5, 0.01);  // y_el
  EXPECT_LT(settle_el, 50.0);
}
