// Hot swap on the real stack (issue 5): rotorlabd's executive in this process (so that the
// malloc guard can watch its RT thread) with real plugins loaded by dlopen from a scratch plugin
// directory, against a real rotorlab-sim over the fixture's RouDi. Two tests, one per ctest
// entry (one iceoryx runtime per process):
//   Lockstep  bumps, shadow, bad plugins refused or rolled back, a rebuilt plugin picked up, live
//             parameters and their rollback, reference ramps, a latched fault and its reset; the
//             simulator's log tells what the rig actually received, period by period.
//   Storm     1 000 swaps between two plugins at 1 kHz in timer mode under the malloc guard: no
//             cycle without a controller, no RT allocation or lock, request-to-commit latency.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "child_process.hpp"
#include "malloc_guard.hpp"
#include "sim_log_reader.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/daemon/executive.hpp"
#include "rotorlab/config/variant.hpp"

using rotorlab::protocol::CommandOutcome;
using rotorlab::protocol::CommandRequest;
using rotorlab::protocol::CommandResult;
using rotorlab::daemon::Executive;
using rotorlab::testing::ChildProcess;

namespace {
const std::string kBin = ROTORLAB_BIN_DIR;
namespace fs = std::filesystem;

// A plugin directory with the real plugins and the test ones.
std::string PluginDir(const std::string& dir) {
  const std::string plugins = dir + "/plugins";
  fs::create_directories(plugins);
  for (const auto& src : {std::string(ROTORLAB_BIN_DIR) + "/../lib/rotorlab/plugins", std::string(ROTORLAB_TEST_PLUGIN_DIR)}) {
    for (const auto& e : fs::directory_iterator(src)) fs::copy_file(e.path(), plugins + "/" + e.path().filename().string());
  }
  return plugins;
}

std::string Config(const std::string& dir, const std::string& tag, int domain, bool lockstep, const std::string& plugins) {
  std::vector<std::pair<std::string, std::string>> edits{
      {"rig.name", "\"it-swap-" + tag + "-" + std::to_string(getpid()) + "\""},
      {"dds.domain", std::to_string(domain)},
      {"executive.timing", lockstep ? "\"lockstep\"" : "\"timer\""},
      {"executive.plugin_dir", "\"" + plugins + "\""},
      {"executive.rollback_window_ms", "300"},
      // The swap engine and its run-time guards, in this process: no preflight in front of them
      // (it runs rotorlab-preflight beside rotorlabd; tests/sdk/sdk_test.sh).
      {"swap.preflight", "false"}};
  if (lockstep) edits.push_back({"sim.mode", "\"lockstep\""});
  return rotorlab::config::WriteDeploymentVariant(std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-sim.toml", dir + "/rig.toml", edits, R"(
[controllers.probe]
plugin = "probe"
[controllers.bad_abi]
plugin = "bad_abi"
[controllers.bad_dims]
plugin = "bad_dims"
[controllers.bad_config]
plugin = "bad_config"
[controllers.no_symbol]
plugin = "no_symbol"
[controllers.missing]
plugin = "not_built"
[controllers.bad_nan]
plugin = "bad_nan"
[controllers.bad_slow]
plugin = "bad_slow"
[controllers.late_nan]
plugin = "bad_nan"
[controllers.late_nan.params]
after = 2000
)");
}

CommandOutcome Do(Executive& e, const std::string& verb, const std::string& target = "", std::vector<double> values = {},
                  const std::string& text = "", double ramp_s = 0.0) {
  CommandRequest r;
  r.verb = rotorlab::protocol::ParseVerb(verb).value();
  r.target = target;
  r.values = std::move(values);
  r.text = text;
  r.ramp_s = ramp_s;
  return e.Submit(r);
}

void WaitForCycle(const Executive& e, uint64_t cycle, double timeout_s = 60.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (e.stats().cycle.load() < cycle && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::microseconds(200));
}

struct Row {
  uint64_t seq;
  double y_az, y_el, u_main, u_tail, x_az, x_el;
};
std::vector<Row> ReadLog(const std::string& path) {
  const auto log = rotorlab::testing::ReadSimLog(path);
  std::vector<Row> rows;
  for (size_t k = 0; k < log.rows.size(); ++k) {
    rows.push_back({static_cast<uint64_t>(log.At(k, "seq")), log.At(k, "y_az"), log.At(k, "y_el"), log.At(k, "u_main"), log.At(k, "u_tail"),
                    log.At(k, "x_az"), log.At(k, "x_el")});
  }
  return rows;
}

// |Δu| across the period in which the command of daemon cycle `cycle` took over (lockstep: the
// command answering sample n is applied over the period logged in row n + 1).
double StepAt(const std::vector<Row>& rows, uint64_t cycle) {
  const Row& before = rows.at(cycle - 1);  // u answering sample cycle − 1
  const Row& after = rows.at(cycle);       // u answering sample cycle
  return std::max(std::abs(after.u_main - before.u_main), std::abs(after.u_tail - before.u_tail));
}
// The largest |Δu| between consecutive periods in [from, to): the steady-state variation.
double SteadyVariation(const std::vector<Row>& rows, uint64_t from, uint64_t to) {
  double m = 0;
  for (uint64_t k = from; k + 1 < to; ++k) {
    m = std::max({m, std::abs(rows[k + 1].u_main - rows[k].u_main), std::abs(rows[k + 1].u_tail - rows[k].u_tail)});
  }
  return m;
}
bool AnySafeOutput(const std::vector<Row>& rows, uint64_t from, uint64_t to) {
  for (uint64_t k = from; k < to && k < rows.size(); ++k) {
    if (rows[k].u_main == 0.0 && rows[k].u_tail == 0.0) return true;
  }
  return false;
}

}  // namespace

TEST(HotSwap, LockstepBumpsBadPluginsRebuildsParamsAndFaults) {
  const std::string dir = rotorlab::testing::MakeScratchDir("hot-swap");
  const std::string plugins = PluginDir(dir);
  const std::string config = Config(dir, "ls", 49, true, plugins);
  rotorlab::daemon::ExecutiveOptions options;
  options.duration_s = 0;
  auto executive = std::make_unique<Executive>(rotorlab::config::LoadDeployment(config), options);
  ChildProcess sim({kBin + "/rotorlab-sim", "--config", config, "--log", dir + "/sim.csv", "--duration", "600"}, dir + "/sim.out", dir + "/sim.err");
  std::thread runner([&] { (void)executive->Run(); });
  Executive& e = *executive;

  // Steady state at the setpoint (0.2, 0.3) after 40 s of rig time (the elevation settles in ≈ 9 s).
  WaitForCycle(e, 40000);
  ASSERT_GE(e.stats().cycle.load(), 40000u) << sim.Stderr();
  std::map<std::string, uint64_t> at;  // effective cycles

  // 1. Bumpless swaps between controllers in steady state.
  auto swap = [&](const std::string& name, const std::string& key) {
    const auto out = Do(e, "swap", name);
    EXPECT_EQ(out.result, CommandResult::kOk) << name << ": " << out.message;
    at[key] = out.effective_cycle;
    WaitForCycle(e, out.effective_cycle + 1000);
  };
  swap("pid_b", "pid_b");  // the same law, a second instance
  swap("pid_c", "pid_c");  // the C plugin: another implementation, no trim feedforward
  swap("lqg", "lqg");      // the LQG: an estimator and synthesized gains, seeded where the rig is
  swap("pid", "pid");
  EXPECT_EQ(e.active_controller(), "pid");

  // 2. Shadow: the candidate runs on live inputs without driving the rig.
  const auto shadow = Do(e, "shadow", "pid_c", {500});
  EXPECT_EQ(shadow.result, CommandResult::kOk) << shadow.message;
  EXPECT_NE(shadow.text.find("\"shadow_cycles\":500"), std::string::npos) << shadow.text;
  EXPECT_EQ(e.active_controller(), "pid");

  // 3. Bad plugins: refused at load, the old controller never interrupted.
  const uint64_t rollbacks_before = e.stats().rollbacks.load();
  for (const auto& [name, why] : std::vector<std::pair<std::string, std::string>>{
           {"bad_abi", "ABI version 99, this rotorlabd speaks 2"},
           {"bad_dims", "needs 3 outputs, rig"},
           {"bad_config", "configure failed: this plugin always refuses its configuration"},
           {"no_symbol", "does not export rotorlab_plugin_entry"},
           {"missing", "no file"},
           {"nonexistent", "no controller 'nonexistent' in the deployment"}}) {
    const auto out = Do(e, "swap", name);
    EXPECT_NE(out.result, CommandResult::kOk) << name;
    EXPECT_NE(out.message.find(why), std::string::npos) << name << ": " << out.message;
    EXPECT_EQ(e.active_controller(), "pid");
  }
  // ... or committed and rolled back automatically within the window, in the same cycle.
  for (const std::string name : {"bad_nan", "bad_slow"}) {
    const auto out = Do(e, "swap", name);
    EXPECT_EQ(out.result, CommandResult::kOk) << name << ": " << out.message;
    at[name] = out.effective_cycle;
    WaitForCycle(e, out.effective_cycle + 200);
    EXPECT_EQ(e.active_controller(), "pid") << name << " was not rolled back";
  }
  EXPECT_EQ(e.stats().rollbacks.load(), rollbacks_before + 2);

  // 4. A rebuilt plugin file is picked up on the next swap.
  fs::copy_file(std::string(ROTORLAB_TEST_PLUGIN_DIR) + "/librotorlab_probe.so", plugins + "/librotorlab_probe.so", fs::copy_options::overwrite_existing);
  EXPECT_EQ(Do(e, "swap", "probe").result, CommandResult::kOk);
  EXPECT_NE(Do(e, "params", "probe").text.find("\"version\":\"1\""), std::string::npos);
  EXPECT_EQ(Do(e, "swap", "pid").result, CommandResult::kOk);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a new mtime for the rebuilt file
  fs::copy_file(std::string(ROTORLAB_TEST_PLUGIN_DIR) + "/librotorlab_probe_v2.so", plugins + "/librotorlab_probe.so",
                fs::copy_options::overwrite_existing);
  EXPECT_EQ(Do(e, "swap", "probe").result, CommandResult::kOk);
  EXPECT_NE(Do(e, "params", "probe").text.find("\"version\":\"2\""), std::string::npos);
  EXPECT_EQ(Do(e, "swap", "pid").result, CommandResult::kOk);
  WaitForCycle(e, e.stats().cycle.load() + 3000);

  // 5. Live parameters: validated, applied at a boundary, versioned, rolled back.
  const auto bad_param = Do(e, "params", "pid", {}, "kp_el=1000");
  EXPECT_EQ(bad_param.result, CommandResult::kInvalid);
  EXPECT_NE(bad_param.message.find("kp_el"), std::string::npos) << bad_param.message;
  const auto set = Do(e, "params", "pid", {}, "kp_el=1.2\nkd_el=2.0");
  EXPECT_EQ(set.result, CommandResult::kOk) << set.message;
  at["params"] = set.effective_cycle;
  EXPECT_GT(set.effective_cycle, 0u);
  const auto shown = Do(e, "params");
  EXPECT_NE(shown.text.find("\"kp_el\":1.2"), std::string::npos) << shown.text;
  EXPECT_NE(shown.text.find("\"param_version\":2"), std::string::npos) << shown.text;
  EXPECT_NE(shown.text.find("\"key\":\"kp_az\",\"type\":\"number\",\"unit\":\"drive units/rad\""), std::string::npos) << shown.text;
  WaitForCycle(e, set.effective_cycle + 1000);
  const auto back = Do(e, "params_rollback", "pid");
  EXPECT_EQ(back.result, CommandResult::kOk) << back.message;
  EXPECT_NE(Do(e, "params").text.find("\"kp_el\":1"), std::string::npos);
  WaitForCycle(e, back.effective_cycle + 1000);

  // 6. A reference ramp.
  const auto ramp = Do(e, "reference", "", {0.25, 0.3}, "", 1.0);
  EXPECT_EQ(ramp.result, CommandResult::kOk) << ramp.message;
  EXPECT_EQ(Do(e, "reference", "", {0.25}).result, CommandResult::kInvalid);
  EXPECT_EQ(Do(e, "reference", "", {NAN, 0.3}).result, CommandResult::kInvalid);
  WaitForCycle(e, ramp.effective_cycle + 15000);

  // 7. A fault outside the rollback window latches the safe output until `reset`.
  const auto late = Do(e, "swap", "late_nan");  // NaN after 2 000 cycles, the window is 300
  EXPECT_EQ(late.result, CommandResult::kOk) << late.message;
  WaitForCycle(e, late.effective_cycle + 2500);
  EXPECT_EQ(e.stats().safety.load(), static_cast<uint8_t>(rotorlab::daemon::Safety::kFault));
  const auto reset = Do(e, "reset");
  EXPECT_EQ(reset.result, CommandResult::kOk) << reset.message;
  at["reset"] = reset.effective_cycle;
  const auto rescue = Do(e, "swap", "pid");  // within late_nan's next 2 000 good cycles
  EXPECT_EQ(rescue.result, CommandResult::kOk) << rescue.message;
  WaitForCycle(e, rescue.effective_cycle + 3000);
  EXPECT_EQ(e.stats().safety.load(), static_cast<uint8_t>(rotorlab::daemon::Safety::kOk));
  const uint64_t last_cycle = e.stats().cycle.load();

  EXPECT_EQ(Do(e, "stop").result, CommandResult::kOk);
  runner.join();
  sim.Signal(SIGTERM);
  ASSERT_EQ(sim.WaitFor(10.0), 0);

  // What the rig received, period by period.
  const auto rows = ReadLog(dir + "/sim.csv");
  ASSERT_GE(rows.size(), last_cycle);
  const double steady = SteadyVariation(rows, at["pid_b"] - 1000, at["pid_b"] - 1);
  const double bump_same = StepAt(rows, at["pid_b"]), bump_c = StepAt(rows, at["pid_c"]), bump_back = StepAt(rows, at["pid"]);
  const double bump_lqg = StepAt(rows, at["lqg"]);
  const double bump_params = StepAt(rows, at["params"]), bump_nan = StepAt(rows, at["bad_nan"] + 21);
  std::printf("actuator step at the swap [drive units]: steady-state variation %.2e; pid->pid_b %.2e, pid_b->pid_c %.2e, pid_c->lqg %.2e, "
              "lqg->pid %.2e; params %.2e; rollback from bad_nan %.2e\n",
              steady, bump_same, bump_c, bump_lqg, bump_back, bump_params, bump_nan);
  // Stated bounds: the same law hands over within 1e-6 drive units, another law within 1e-3.
  EXPECT_LT(bump_same, 1e-6);
  EXPECT_LT(bump_c, 1e-3);
  EXPECT_LT(bump_back, 1e-3);
  EXPECT_LT(bump_lqg, 1e-3);
  EXPECT_LT(bump_params, 1e-3);
  EXPECT_LT(bump_nan, 1e-3);
  // No period without a controller from steady state until the deliberate fault.
  EXPECT_FALSE(AnySafeOutput(rows, 40000, late.effective_cycle + 1990)) << "a swap, a refusal or a rollback interrupted the controller";
  EXPECT_TRUE(AnySafeOutput(rows, late.effective_cycle + 2000, at["reset"]));  // the latched fault
  EXPECT_FALSE(AnySafeOutput(rows, rescue.effective_cycle + 1, last_cycle));
  // The ramp reached its target.
  EXPECT_NEAR(rows[ramp.effective_cycle + 14000].x_az, 0.25, 0.01);
}

TEST(HotSwap, StormOf1000SwapsAt1kHz) {
  const char* env = std::getenv("ROTORLAB_SWAPS");  // bench/swap.sh asks for more
  const int swaps = env != nullptr ? std::atoi(env) : 1000;
  const std::string dir = rotorlab::testing::MakeScratchDir("hot-swap-storm");
  const std::string config = Config(dir, "storm", 50, false, PluginDir(dir));
  auto executive = std::make_unique<Executive>(rotorlab::config::LoadDeployment(config), rotorlab::daemon::ExecutiveOptions{});
  ChildProcess sim({kBin + "/rotorlab-sim", "--config", config}, dir + "/sim.out", dir + "/sim.err");
  std::thread runner([&] { (void)executive->Run(); });
  Executive& e = *executive;
  WaitForCycle(e, 3000);
  ASSERT_GE(e.stats().cycle.load(), 3000u) << sim.Stderr();

  // Steady state, for comparison: 3 s without swaps.
  ASSERT_EQ(Do(e, "timing_reset").result, CommandResult::kOk);
  const uint64_t steady_overruns0 = e.stats().overruns.load();
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const auto steady = e.timing().cycle_time.Snapshot();
  const uint64_t steady_overruns = e.stats().overruns.load() - steady_overruns0;

  ASSERT_EQ(Do(e, "timing_reset").result, CommandResult::kOk);
  const uint64_t cycle0 = e.stats().cycle.load(), commands0 = e.stats().commands.load(), stale0 = e.stats().stale_cycles.load();
  const uint64_t rollbacks0 = e.stats().rollbacks.load(), overruns0 = e.stats().overruns.load();
  rotorlab::testing::ArmMallocGuard(Executive::kRtThreadName);
  std::vector<uint64_t> latency;
  int refused = 0;
  for (int k = 0; k < swaps; ++k) {
    const uint64_t asked = e.stats().cycle.load();
    const auto out = Do(e, "swap", k % 2 == 0 ? "pid_b" : "pid");
    if (out.result != CommandResult::kOk) {
      ++refused;
      ADD_FAILURE() << "swap " << k << ": " << out.message;
      continue;
    }
    latency.push_back(out.effective_cycle - asked);
  }
  const auto counts = rotorlab::testing::DisarmMallocGuard();
  const auto storm = e.timing().cycle_time.Snapshot();
  const uint64_t cycles = e.stats().cycle.load() - cycle0, commands = e.stats().commands.load() - commands0;
  const uint64_t stale = e.stats().stale_cycles.load() - stale0, overruns = e.stats().overruns.load() - overruns0;
  EXPECT_EQ(Do(e, "stop").result, CommandResult::kOk);
  runner.join();
  sim.Signal(SIGTERM);
  (void)sim.WaitFor(5.0);

  EXPECT_EQ(refused, 0);
  EXPECT_EQ(e.stats().rollbacks.load(), rollbacks0);
  // No cycle without a controller: every cycle published its command, none on the safe output.
  EXPECT_EQ(commands, cycles);
  EXPECT_EQ(stale, 0u);
  EXPECT_EQ(e.stats().safety.load(), static_cast<uint8_t>(rotorlab::daemon::Safety::kOk));
  rotorlab::testing::ExpectNoAllocationsOrLocks(counts, "the RT thread");
  std::sort(latency.begin(), latency.end());
  ASSERT_FALSE(latency.empty());
  // A swap commits at the first cycle boundary after its request (docs/performance.md): counted
  // from the cycle read just before the request, 1 or 2. The tail beyond p99 is this thread's own
  // preemption between that read and the request (it is not the RT thread), so it is printed.
  EXPECT_LE(latency[latency.size() / 2], 2u) << "median request-to-commit";
  EXPECT_LE(latency[latency.size() * 99 / 100], 2u) << "p99 request-to-commit";
  std::printf("%d swaps in %llu cycles (%.1f s): request-to-commit latency [cycles] min %llu, median %llu, p99 %llu, max %llu; "
              "cycle time p99.9 %.1f us during the storm vs %.1f us steady (max %.1f vs %.1f); overruns %llu during vs %llu in 3 s steady; "
              "RT thread: %llu mallocs, %llu frees, %llu mutex locks (+%llu inside iceoryx)\n",
              swaps, static_cast<unsigned long long>(cycles), static_cast<double>(cycles) / 1000.0, static_cast<unsigned long long>(latency.front()),
              static_cast<unsigned long long>(latency[latency.size() / 2]), static_cast<unsigned long long>(latency[latency.size() * 99 / 100]),
              static_cast<unsigned long long>(latency.back()), 1e-3 * static_cast<double>(storm.p999_ns), 1e-3 * static_cast<double>(steady.p999_ns),
              1e-3 * static_cast<double>(storm.max_ns), 1e-3 * static_cast<double>(steady.max_ns), static_cast<unsigned long long>(overruns),
              static_cast<unsigned long long>(steady_overruns), static_cast<unsigned long long>(counts.mallocs),
              static_cast<unsigned long long>(counts.frees), static_cast<unsigned long long>(counts.mutex_locks),
              static_cast<unsigned long long>(counts.iceoryx_mutex_locks));
}
