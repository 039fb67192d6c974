// The command verbs of the `rotorlab` CLI against a real rotorlabd over DDS (issue 5, docs/cli.md):
// each applied command exits 0 with the cycle it took effect; each refused one exits 4 with the
// daemon's reason on stderr; `stop` ends the daemon cleanly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "child_process.hpp"
#include "rotorlab/config/variant.hpp"

using rotorlab::testing::ChildProcess;

namespace {
constexpr int kDomain = 51;
const std::string kBin = ROTORLAB_BIN_DIR;

struct Cli {
  int rc;
  std::string out, err;
};
}  // namespace

TEST(CommandsCli, EveryVerbAppliesOrSaysWhyNot) {
  const std::string dir = rotorlab::testing::MakeScratchDir("commands-cli");
  const std::string config = rotorlab::config::WriteDeploymentVariant(std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-sim.toml", dir + "/rig.toml",
                                                             {{"rig.name", "\"it-cli-" + std::to_string(getpid()) + "\""},
                                                              {"dds.domain", std::to_string(kDomain)}});
  ChildProcess sim({kBin + "/rotorlab-sim", "--config", config}, dir + "/sim.out", dir + "/sim.err");
  ChildProcess daemon({kBin + "/rotorlabd", "--config", config}, dir + "/daemon.out", dir + "/daemon.err");
  int n = 0;
  auto cli = [&](std::vector<std::string> args) {
    args.insert(args.begin(), kBin + "/rotorlab");
    args.insert(args.end(), {"-c", config});
    const std::string scratch = dir + "/cli" + std::to_string(++n);
    const auto [rc, out] = rotorlab::testing::RunCapture(args, scratch, 30.0);
    return Cli{rc, out, ChildProcess::ReadFile(scratch + ".err")};
  };
  ASSERT_EQ(cli({"status", "--timeout", "10"}).rc, 0) << daemon.Stderr();
  std::this_thread::sleep_for(std::chrono::seconds(2));

  auto swapped = cli({"swap", "pid_c", "--json"});
  EXPECT_EQ(swapped.rc, 0) << swapped.err;
  EXPECT_NE(swapped.out.find("\"verb\":\"swap\""), std::string::npos) << swapped.out;
  EXPECT_NE(swapped.out.find("\"result\":0,\"message\":\"'pid_c' active (was 'pid')\",\"effective_cycle\":"), std::string::npos) << swapped.out;
  const auto unknown = cli({"swap", "nope"});
  EXPECT_EQ(unknown.rc, 4);
  EXPECT_NE(unknown.err.find("no controller 'nope' in the deployment (configured: lqg, open_loop, pid, pid_b, pid_c)"), std::string::npos) << unknown.err;
  const auto again = cli({"swap", "pid_c"});
  EXPECT_EQ(again.rc, 4);
  EXPECT_NE(again.err.find("already active"), std::string::npos) << again.err;

  const auto params = cli({"params", "--json"});
  EXPECT_EQ(params.rc, 0) << params.err;
  EXPECT_NE(params.out.find("\"data\":{\"controller\":\"pid_c\",\"plugin\":\"pid_c\",\"version\":\"1.0.0\",\"active\":true"), std::string::npos) << params.out;
  EXPECT_NE(params.out.find("{\"key\":\"kp\",\"type\":\"numbers\""), std::string::npos) << params.out;
  const auto live = cli({"params", "--set", "kp=1.4,0.9"});
  EXPECT_EQ(live.rc, 0) << live.err;
  EXPECT_NE(live.out.find("version 2 in effect"), std::string::npos) << live.out;
  const auto bad = cli({"params", "--set", "kp=1000,1"});
  EXPECT_EQ(bad.rc, 4);
  EXPECT_NE(bad.err.find("parameter 'kp'[0]: expected a number in [-100, 100]"), std::string::npos) << bad.err;
  const auto stored = cli({"params", "pid", "--set", "kp_el=1.1"});
  EXPECT_EQ(stored.rc, 0) << stored.err;
  EXPECT_NE(stored.out.find("they apply at its next swap"), std::string::npos) << stored.out;

  EXPECT_EQ(cli({"set", "reference", "0.1,0.25", "--ramp", "0.5"}).rc, 0);
  // The demo deployment sets no envelope: it gets the TRMS's stops less a margin, and a reference
  // beyond it is refused with the range (issue 18: "set reference 5,9" was accepted).
  const auto beyond = cli({"set", "reference", "5,9"});
  EXPECT_EQ(beyond.rc, 4);
  EXPECT_NE(beyond.err.find("reference 0 = 5 is outside the rig's envelope [-2.25, 2.25] (its mechanical stops less a margin)"), std::string::npos) << beyond.err;
  const auto high = cli({"set", "reference", "0.1,0.95"});
  EXPECT_EQ(high.rc, 4);
  EXPECT_NE(high.err.find("reference 1 = 0.95 is outside the rig's envelope [-1.44226, 0.87146]"), std::string::npos) << high.err;
  const auto short_ref = cli({"set", "reference", "0.1"});
  EXPECT_EQ(short_ref.rc, 4);
  EXPECT_NE(short_ref.err.find("expected 2 reference values, got 1"), std::string::npos) << short_ref.err;

  const auto shadow = cli({"shadow", "pid", "--cycles", "200", "--json"});
  EXPECT_EQ(shadow.rc, 0) << shadow.err;
  EXPECT_NE(shadow.out.find("\"data\":{\"shadow_cycles\":200,\"max_abs_diff\":["), std::string::npos) << shadow.out;

  // Status is published every 500 ms: wait for one from after the shadow phase.
  Cli status;
  for (int i = 0; i < 20; ++i) {
    status = cli({"status", "--json"});
    if (status.out.find("\"candidate\":\"\"") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  EXPECT_NE(status.out.find("\"controller\":\"pid_c\",\"candidate\":\"\",\"param_version\":2,\"swaps\":1,\"rollbacks\":0"), std::string::npos)
      << status.out;
  EXPECT_NE(status.out.find("\"envelope\":\"az[rad] [-2.25, 2.25], el[rad] [-1.44226, 0.87146] (mechanical stops less a margin); rate az[rad] <= 15/s, el[rad] <= 6/s over 20 ms (the plant's speed bounds)\""), std::string::npos) << status.out;
  EXPECT_EQ(cli({"reset"}).rc, 0);

  // excite (issue 22): an open-loop PRBS on the tail around 0.02 reaches the rig from the cycle the
  // command names; the recorded input takes the signal's two levels. Refusals by the daemon (a
  // channel, a band past half the rate) exit 4 with the reason; a malformed file is the CLI's (2).
  auto write = [&](const char* name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  const std::string entry = "[[excitation]]\nchannel = \"tail\"\nsignal = \"prbs\"\namplitude = 0.05\nt = 0.5\nduration_s = 6.0\nseed = 3\n";
  const auto excited = cli({"excite", write("excite.toml", entry + "band_hz = 20\nopen_loop = true\ntrim = 0.02\n")});
  EXPECT_EQ(excited.rc, 0) << excited.err;
  EXPECT_NE(excited.out.find("excitation from cycle"), std::string::npos) << excited.out;
  EXPECT_NE(excited.out.find("prbs on 'tail' from 0.5 s for 6 s (amplitude 0.05, open loop)"), std::string::npos) << excited.out;
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  const auto recorded = cli({"record", "--out", dir + "/excited.csv", "--seconds", "2"});
  ASSERT_EQ(recorded.rc == 0 || recorded.rc == 5, true) << recorded.err;  // 5: some samples lost (best effort)
  std::ifstream csv(dir + "/excited.csv");
  std::string line;
  std::getline(csv, line);
  size_t column = 0, at = 0;
  for (size_t comma = 0; (comma = line.find(',', at)) != std::string::npos || at < line.size(); at = comma + 1, ++column) {
    if (line.substr(at, line.find('[', at) - at).rfind("u_tail", 0) == 0) break;
    if (comma == std::string::npos) break;
  }
  size_t rows = 0, at_levels = 0;
  while (std::getline(csv, line)) {
    std::stringstream cells(line);
    std::string cell;
    for (size_t i = 0; i <= column && std::getline(cells, cell, ','); ++i) {
    }
    const double u_tail = std::stod(cell);
    ++rows;
    at_levels += std::abs(std::abs(u_tail - 0.02) - 0.05) < 1e-9 ? 1 : 0;
  }
  EXPECT_GT(rows, 100U);
  EXPECT_EQ(at_levels, rows) << "every recorded tail input is 0.02 ± 0.05 while the open-loop PRBS runs";
  const auto rotor = cli({"excite", write("rotor.toml", "[[excitation]]\nchannel = \"rotor\"\nsignal = \"prbs\"\namplitude = 0.05\nduration_s = 1\nband_hz = 2\n")});
  EXPECT_EQ(rotor.rc, 4);
  EXPECT_NE(rotor.err.find("excitation channel 'rotor' is not an input of trms (main, tail)"), std::string::npos) << rotor.err;
  const auto fast = cli({"excite", write("fast.toml", entry + "band_hz = 600\n")});
  EXPECT_EQ(fast.rc, 4);
  EXPECT_NE(fast.err.find("half the rate"), std::string::npos) << fast.err;
  const auto malformed = cli({"excite", write("bad.toml", entry + "band_hz = 2\nwhen = 3\n")});
  EXPECT_EQ(malformed.rc, 2);
  EXPECT_NE(malformed.err.find("excitation[0].when"), std::string::npos) << malformed.err;
  const auto cancelled = cli({"excite", "--cancel"});
  EXPECT_EQ(cancelled.rc, 0) << cancelled.err;
  EXPECT_NE(cancelled.out.find("excitation cancelled"), std::string::npos) << cancelled.out;

  // A command to another rig on the same domain is not sent to this one's reader: the client
  // waits for the endpoints of the rig it addresses (on a domain with two rigs, the other's
  // reader may be discovered first, and a volatile write reaches only the matched ones).
  const auto elsewhere = cli({"timing", "reset", "--rig", "it-cli-absent", "--timeout", "2"});
  EXPECT_EQ(elsewhere.rc, 2) << elsewhere.err;
  EXPECT_NE(elsewhere.err.find("no command reader from rig 'it-cli-absent'"), std::string::npos) << elsewhere.err;

  const auto stop = cli({"stop"});
  EXPECT_EQ(stop.rc, 0) << stop.err;
  EXPECT_EQ(daemon.WaitFor(5.0), 0) << daemon.Stderr();
  sim.Signal(SIGTERM);
  EXPECT_EQ(sim.WaitFor(5.0), 0);
}
