// rotorlabd under a NOTIFY_SOCKET harness (issue 8): READY=1 arrives only after the first good
// cycle; STATUS= says what the daemon is doing; WATCHDOG=1 comes while the RT loop advances and
// stops while it is stalled (lockstep, with the simulator stopped by SIGSTOP), and resumes; SIGTERM
// ends with STOPPING=1. And `rotorlabd --check-config`.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <chrono>
#include <fstream>
#include <string>
#include <thread>

#include "child_process.hpp"
#include "notify_socket.hpp"
#include "rotorlab/config/variant.hpp"

using rotorlab::testing::ChildProcess;
using rotorlab::testing::CountContaining;

namespace {
constexpr int kDomain = 58;
const std::string kBin = ROTORLAB_BIN_DIR;

std::string LockstepVariant(const std::string& dir, const std::string& rig) {
  return rotorlab::config::WriteDeploymentVariant(std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-lockstep.toml", dir + "/rig.toml",
                                         {{"rig.name", "\"" + rig + "\""}, {"dds.domain", std::to_string(kDomain)}});
}
}  // namespace

TEST(Service, ReadyStatusWatchdogAndStopping) {
  const std::string dir = rotorlab::testing::MakeScratchDir("service");
  const std::string config = LockstepVariant(dir, "it-svc-" + std::to_string(getpid()));
  rotorlab::testing::NotifySocket notify(dir + "/notify.sock");
  ChildProcess daemon({kBin + "/rotorlabd", "--config", config}, dir + "/d.out", dir + "/d.err", {notify.Env(), "WATCHDOG_USEC=200000"});

  // Before any sample there is no good cycle: a status, but no READY and no watchdog ping.
  std::vector<std::string> early;
  ASSERT_TRUE(notify.WaitFor("STATUS=", 10.0, &early)) << daemon.Stderr();
  for (const auto& m : notify.Collect(1.0)) early.push_back(m);
  EXPECT_EQ(CountContaining(early, "READY=1"), 0U);
  EXPECT_EQ(CountContaining(early, "WATCHDOG=1"), 0U) << "the RT loop does not advance without samples in lockstep";
  EXPECT_NE(early.front().find("waiting for the first good cycle"), std::string::npos) << early.front();

  ChildProcess sim({kBin + "/rotorlab-sim", "--config", config}, dir + "/s.out", dir + "/s.err");
  std::vector<std::string> seen;
  ASSERT_TRUE(notify.WaitFor("READY=1", 10.0, &seen)) << daemon.Stderr();
  const auto running = notify.Collect(1.5);
  std::printf("while running: %zu watchdog pings in 1.5 s (WATCHDOG_USEC 200 ms)\n", CountContaining(running, "WATCHDOG=1"));
  EXPECT_GE(CountContaining(running, "WATCHDOG=1"), 5U);
  EXPECT_GE(CountContaining(running, "STATUS=rig '"), 1U);
  bool says_running = false;
  for (const auto& m : running) says_running = says_running || (m.find("controller 'pid'") != std::string::npos && m.find("running") != std::string::npos);
  EXPECT_TRUE(says_running);

  // The simulator stopped: time stands still in lockstep, the RT loop stalls, the pings stop. Kept
  // under 1.5 s: RouDi declares a process that sends no keep-alive for 1.5 s dead and releases its
  // ports, after which the pair cannot resume (issue 10's SIGSTOP tests will have to deal with it).
  sim.Signal(SIGSTOP);
  (void)notify.Collect(0.25);  // one ping may already be on its way
  const auto stalled = notify.Collect(0.8);
  std::printf("stalled: %zu watchdog pings in 0.8 s (8 expected while running)\n", CountContaining(stalled, "WATCHDOG=1"));
  EXPECT_EQ(CountContaining(stalled, "WATCHDOG=1"), 0U);
  sim.Signal(SIGCONT);
  EXPECT_TRUE(notify.WaitFor("WATCHDOG=1", 2.0)) << "pings resume with the RT loop";

  daemon.Signal(SIGTERM);
  EXPECT_TRUE(notify.WaitFor("STOPPING=1", 5.0));
  EXPECT_EQ(daemon.WaitFor(5.0), 0) << daemon.Stderr();
  sim.Signal(SIGTERM);
  (void)sim.WaitFor(5.0);
}

TEST(Service, CheckConfigConfiguresEveryControllerAndRunsNothing) {
  const std::string dir = rotorlab::testing::MakeScratchDir("check-config");
  for (const char* shipped : {"trms-sim.toml", "trms-lqg.toml", "trms-ta-lqg.toml", "trms-t1.toml", "trms-it2.toml", "ce150-lmn.toml", "quad-pid.toml", "quad-stand.toml",
                              "trms-lockstep.toml", "trms-comedi.toml"}) {
    const auto [rc, out] =
        rotorlab::testing::RunCapture({kBin + "/rotorlabd", "--check-config", std::string(ROTORLAB_SOURCE_DIR) + "/config/" + shipped}, dir + "/c", 60.0);
    EXPECT_EQ(rc, 0) << shipped << ": " << ChildProcess::ReadFile(dir + "/c.err");
    EXPECT_NE(out.find(": ok: rig '"), std::string::npos) << out;
  }
  const std::string bad = rotorlab::config::WriteDeploymentVariant(std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-lqg.toml", dir + "/bad.toml",
                                                          {{"controllers.lqg.params.r", "[1.0, 0.0]"}});
  const auto [rc, out] = rotorlab::testing::RunCapture({kBin + "/rotorlabd", "--check-config", bad}, dir + "/b", 60.0);
  EXPECT_EQ(rc, 2);
  const std::string err = ChildProcess::ReadFile(dir + "/b.err");
  EXPECT_NE(err.find("controller 'lqg' refused its configuration"), std::string::npos) << err;
  EXPECT_NE(err.find("parameter 'r'"), std::string::npos) << err;
  const std::string typo = rotorlab::config::WriteDeploymentVariant(std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-lqg.toml", dir + "/typo.toml",
                                                           {{"executive.rate_hz", "\"fast\""}});
  const auto [rc2, out2] = rotorlab::testing::RunCapture({kBin + "/rotorlabd", "--check-config", typo}, dir + "/t", 60.0);
  EXPECT_EQ(rc2, 2);
  EXPECT_NE(ChildProcess::ReadFile(dir + "/t.err").find("executive.rate_hz"), std::string::npos);
}

TEST(Service, SighupReloadsControllerParametersLive) {
  const std::string dir = rotorlab::testing::MakeScratchDir("sighup");
  const std::string rig = "it-hup-" + std::to_string(getpid());
  const std::string config = LockstepVariant(dir, rig);
  ChildProcess daemon({kBin + "/rotorlabd", "--config", config}, dir + "/d.out", dir + "/d.err");
  ChildProcess sim({kBin + "/rotorlab-sim", "--config", config}, dir + "/s.out", dir + "/s.err");
  auto params = [&]() {
    return rotorlab::testing::RunCapture({kBin + "/rotorlab", "params", "pid", "-c", config, "--json"}, dir + "/p", 30.0);
  };
  const auto [rc0, before] = params();
  ASSERT_EQ(rc0, 0) << ChildProcess::ReadFile(dir + "/p.err") << daemon.Stderr();
  EXPECT_NE(before.find("\"kp_az\""), std::string::npos) << before;

  // Edit the file as an operator would, then SIGHUP: the new gain is in effect, live.
  std::string text = ChildProcess::ReadFile(config);
  const auto at = text.find("kp_az = 1.5");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 11, "kp_az = 1.7");
  std::ofstream(config) << text;
  daemon.Signal(SIGHUP);
  bool applied = false;
  for (int i = 0; i < 50 && !applied; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    applied = daemon.Stderr().find("SIGHUP: parameters of 'pid' version 2 in effect") != std::string::npos;
  }
  EXPECT_TRUE(applied) << daemon.Stderr();
  const auto [rc1, after] = params();
  EXPECT_EQ(rc1, 0);
  EXPECT_NE(after.find("1.7"), std::string::npos) << after;
  EXPECT_TRUE(daemon.running()) << "a reload is not a restart";

  // A file that no longer loads changes nothing.
  std::ofstream(config) << "[rig]\nname = 'broken\n";
  daemon.Signal(SIGHUP);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_NE(daemon.Stderr().find("parameters unchanged"), std::string::npos) << daemon.Stderr();
  EXPECT_TRUE(daemon.running());
  daemon.Signal(SIGTERM);
  EXPECT_EQ(daemon.WaitFor(5.0), 0) << daemon.Stderr();
  sim.Signal(SIGTERM);
  (void)sim.WaitFor(5.0);
}

// The hardware driver without its card: a clear message, not a hang; and a deployment without a
// [comedi] table is refused as a configuration error (the per-period logic is unit-tested on a
// fake card in drivers/comedi/tests).
TEST(Service, ComediDriverSaysWhatIsMissing) {
  const std::string dir = rotorlab::testing::MakeScratchDir("comedi");
  ChildProcess nocard({kBin + "/rotorlab-comedi", "--config", std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-comedi.toml"}, dir + "/a.out", dir + "/a.err");
  EXPECT_EQ(nocard.WaitFor(10.0), 1);
  EXPECT_NE(nocard.Stderr().find("cannot open /dev/comedi0"), std::string::npos) << nocard.Stderr();
  ChildProcess notable({kBin + "/rotorlab-comedi", "--config", std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-sim.toml"}, dir + "/b.out", dir + "/b.err");
  EXPECT_EQ(notable.WaitFor(10.0), 2);
  EXPECT_NE(notable.Stderr().find("missing table [comedi]"), std::string::npos) << notable.Stderr();
}
