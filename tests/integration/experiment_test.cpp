// `rotorlab experiment` end to end: the real binary starts rotorlabd and rotorlab-sim (on the
// fixture's iox-roudi) and records State over DDS. The schedules must land on their exact cycles,
// nothing may be lost, and a run must be reproducible byte for byte.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "child_process.hpp"
#include "rotorlab/common/csv_table.hpp"
#include "rotorlab/control/excitation.hpp"

namespace {

const std::string kBin = ROTORLAB_BIN_DIR;

std::string WriteScenario(const std::string& dir, const std::string& body) {
  const std::string path = dir + "/scenario.toml";
  std::ofstream(path) << "[experiment]\nconfig = \"" << ROTORLAB_SOURCE_DIR << "/config/trms-sim.toml\"\n" << body;
  return path;
}

const char* kScenario = R"(controller = "pid"
duration_s = 4.0
seed = 3
[[reference]]
t = 0.0
value = [0.0, 0.0]
[[reference]]
t = 1.0
value = [0.2, 0.1]
[[reference]]
t = 2.0
value = [0.0, 0.0]
ramp_s = 0.5
[[swap]]
t = 2.5
controller = "lqg"
[[disturbance]]
t = 3.0
duration_s = 0.1
channel = "el_torque_nm"
value = 0.02
[noise]
sigma = [0.002, 0.002]
[plant.scale]
k_v = 1.05
)";

}  // namespace

TEST(Experiment, SchedulesLandOnTheirCyclesAndNothingIsLost) {
  const std::string dir = rotorlab::testing::MakeScratchDir("experiment");
  const std::string scenario = WriteScenario(dir, kScenario);
  rotorlab::ChildProcess run({kBin + "/rotorlab", "experiment", scenario, "--out", dir + "/a"}, dir + "/a.out", dir + "/a.err");
  ASSERT_EQ(run.WaitFor(120.0), 0) << run.Stderr();

  const auto data = rotorlab::ReadCsv(dir + "/a/data.csv", {"controller"});
  ASSERT_EQ(data.rows.size(), 4001U);  // t = 0 … 4 s at 1 kHz
  const size_t t = data.Column("t_s"), cycle = data.Column("cycle"), r_az = data.Column("r_az"), r_el = data.Column("r_el");
  for (size_t k = 0; k < data.rows.size(); ++k) {
    ASSERT_EQ(data.rows[k][cycle], static_cast<double>(k + 1)) << "a cycle missing or repeated at row " << k;
    const double time = data.rows[k][t];
    ASSERT_NEAR(time, 1e-3 * static_cast<double>(k), 1e-9);
    // The step at t = 1 s, the ramp from t = 2 s over 0.5 s, on exact cycles.
    const double expected_az = time < 0.9995 ? 0.0 : time < 1.9995 ? 0.2 : std::max(0.0, 0.2 * (1.0 - (time - 2.0) / 0.5));
    ASSERT_NEAR(data.rows[k][r_az], expected_az, 1e-9) << "t = " << time;
    ASSERT_NEAR(data.rows[k][r_el], expected_az / 2.0, 1e-9) << "t = " << time;
    // The swap at t = 2.5 s, exactly.
    ASSERT_EQ(data.text[k][0], time < 2.4995 ? "pid" : "lqg") << "t = " << time;
  }
  // The noise is there on y, and not on y_true.
  double max_noise = 0.0;
  for (const auto& row : data.rows) max_noise = std::max(max_noise, std::abs(row[data.Column("y_az")] - row[data.Column("y_true_az")]));
  EXPECT_GT(max_noise, 0.004);
  EXPECT_LT(max_noise, 0.02);

  std::ifstream metrics_file(dir + "/a/metrics.json");
  const std::string metrics((std::istreambuf_iterator<char>(metrics_file)), std::istreambuf_iterator<char>());
  EXPECT_NE(metrics.find("\"lost_samples\":0"), std::string::npos) << metrics;
  for (const char* axis : {"\"az\":{", "\"el\":{"}) EXPECT_NE(metrics.find(axis), std::string::npos) << metrics;
  for (const char* key : {"rise_s", "settling_s", "overshoot", "sse", "iae", "ise", "effort", "peak_u"}) {
    EXPECT_NE(metrics.find(std::string("\"") + key + "\":"), std::string::npos) << key;
  }
  EXPECT_NE(metrics.find("{\"t_s\":2.5"), std::string::npos) << metrics;  // the swap, in "controllers"
  for (const char* png : {"/a/outputs.png", "/a/inputs.png"}) {
    std::ifstream in(dir + png, std::ios::binary);
    char sig[4] = {};
    in.read(sig, 4);
    EXPECT_EQ(std::string(sig + 1, 3), "PNG") << png;
  }
  // The derived deployment is kept, and loads.
  EXPECT_TRUE(std::filesystem::exists(dir + "/a/deployment.toml"));

  // The same scenario again: the same data, byte for byte (lockstep, seeded noise).
  rotorlab::ChildProcess again({kBin + "/rotorlab", "experiment", scenario, "--out", dir + "/b", "--no-plots", "-q"}, dir + "/b.out", dir + "/b.err");
  ASSERT_EQ(again.WaitFor(120.0), 0) << again.Stderr();
  EXPECT_EQ(rotorlab::ChildProcess::ReadFile(dir + "/a/data.csv"), rotorlab::ChildProcess::ReadFile(dir + "/b/data.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/b/outputs.png"));
}

// [[excitation]] (issue 22) through the whole stack: the recorded input is the generator's signal,
// exactly, open loop around its trim, and added to the PID's output closed loop; outside its window
// the input is the controller's alone.
TEST(Experiment, ExcitationReachesTheRecordedInput) {
  const std::string dir = rotorlab::testing::MakeScratchDir("experiment-excitation");
  const std::string scenario = WriteScenario(dir, R"(controller = "pid"
duration_s = 3.0
[[reference]]
t = 0.0
value = [0.0, 0.1]
[[excitation]]
channel = "tail"
signal = "prbs"
amplitude = 0.05
t = 1.0
duration_s = 1.0
band_hz = 20
seed = 5
open_loop = true
trim = 0.02
[[excitation]]
channel = "main"
signal = "chirp"
amplitude = 0.03
t = 0.5
duration_s = 2.0
f0_hz = 0.5
f1_hz = 5
)");
  rotorlab::ChildProcess run({kBin + "/rotorlab", "experiment", scenario, "--out", dir + "/x", "--no-plots", "-q"}, dir + "/x.out", dir + "/x.err");
  ASSERT_EQ(run.WaitFor(120.0), 0) << run.Stderr();
  const auto data = rotorlab::ReadCsv(dir + "/x/data.csv", {"controller"});
  ASSERT_EQ(data.rows.size(), 3001U);
  rotorlab::control::ExcitationSpec prbs;
  prbs.kind = rotorlab::control::ExcitationKind::kPrbs;
  prbs.amplitude = 0.05;
  prbs.duration_s = 1.0;
  prbs.band_hi_hz = 20;
  prbs.seed = 5;
  const rotorlab::control::ExcitationSignal expected(prbs, 1e-3);
  const size_t t = data.Column("t_s"), tail = data.Column("u_tail");
  size_t excited = 0;
  for (size_t k = 0; k < data.rows.size(); ++k) {
    const double time = data.rows[k][t];
    if (time >= 0.9995 && time < 1.9995) {
      ASSERT_NEAR(data.rows[k][tail], 0.02 + expected.At(time - 1.0), 1e-12) << "t = " << time;
      ++excited;
    } else {
      ASSERT_NE(std::abs(data.rows[k][tail] - 0.02), 0.05) << "no PRBS level outside the window, t = " << time;
    }
  }
  EXPECT_EQ(excited, 1000U);
  // The chirp is added to the PID's output: the same run without it differs on the main input
  // from t = 0.5 s on, not before.
  const std::string plain = WriteScenario(dir, R"(controller = "pid"
duration_s = 3.0
[[reference]]
t = 0.0
value = [0.0, 0.1]
)");
  rotorlab::ChildProcess base({kBin + "/rotorlab", "experiment", plain, "--out", dir + "/p", "--no-plots", "-q"}, dir + "/p.out", dir + "/p.err");
  ASSERT_EQ(base.WaitFor(120.0), 0) << base.Stderr();
  const auto without = rotorlab::ReadCsv(dir + "/p/data.csv", {"controller"});
  const size_t main = data.Column("u_main");
  for (size_t k = 0; k < 500; ++k) ASSERT_EQ(data.rows[k][main], without.rows[k][main]) << "before the chirp, row " << k;
  // Its first excited cycle: the PID's output plus the chirp's first sample (sin 0 = 0), then apart.
  double largest = 0;
  for (size_t k = 500; k < 2500; ++k) largest = std::max(largest, std::abs(data.rows[k][main] - without.rows[k][main]));
  EXPECT_GT(largest, 0.02);
}

TEST(Experiment, BadScenarioIsRefusedBeforeAnythingStarts) {
  const std::string dir = rotorlab::testing::MakeScratchDir("experiment-bad");
  const std::string scenario = WriteScenario(dir, "duration_s = 1\n[[swap]]\nt = 0.5\ncontroller = \"pdi\"\n");
  rotorlab::ChildProcess run({kBin + "/rotorlab", "experiment", scenario, "--out", dir + "/out"}, dir + "/out.txt", dir + "/err.txt");
  EXPECT_EQ(run.WaitFor(30.0), 2);
  EXPECT_NE(run.Stderr().find("swap.controller"), std::string::npos) << run.Stderr();
  EXPECT_NE(run.Stderr().find("scenario.toml:6"), std::string::npos) << run.Stderr();
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/data.csv"));

  const std::string unknown = WriteScenario(dir, "duration_s = 1\n[noise]\nsigma = [0.1, 0.1]\nmean = 0\n");
  rotorlab::ChildProcess run2({kBin + "/rotorlab", "experiment", unknown, "--out", dir + "/out"}, dir + "/out.txt", dir + "/err.txt");
  EXPECT_EQ(run2.WaitFor(30.0), 2);
  EXPECT_NE(run2.Stderr().find("noise.mean"), std::string::npos) << run2.Stderr();
}

// Every shipped scenario (experiments/) loads, derives its deployment and configures its
// controllers: they cannot rot unnoticed, though CI does not run them all (docs/results.md).
TEST(Experiment, ShippedScenariosPassTheCheck) {
  const std::string dir = rotorlab::testing::MakeScratchDir("experiment-check");
  size_t checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(ROTORLAB_SOURCE_DIR) + "/experiments")) {
    if (entry.path().extension() != ".toml") continue;
    rotorlab::ChildProcess check({kBin + "/rotorlab", "experiment", entry.path().string(), "--out", dir, "--check"}, dir + "/out.txt", dir + "/err.txt");
    EXPECT_EQ(check.WaitFor(30.0), 0) << entry.path() << ": " << check.Stderr();
    ++checked;
  }
  EXPECT_GE(checked, 10U);
  // A parameter the plugin refuses is found by the check too.
  const std::string bad = WriteScenario(dir, "duration_s = 1\ncontroller = \"lqg\"\n[controller.params]\nq = [1.0, 2.0]\n");
  rotorlab::ChildProcess check({kBin + "/rotorlab", "experiment", bad, "--out", dir, "--check"}, dir + "/out.txt", dir + "/err.txt");
  EXPECT_EQ(check.WaitFor(30.0), 2);
  EXPECT_NE(check.Stderr().find("parameter 'q'"), std::string::npos) << check.Stderr();
}
