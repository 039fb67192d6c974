// The swap engine alone: no RouDi, no simulator, no DDS. Real plugins (the test plugins and
// trms_pid, dlopened), the real mailbox, event queue and supervisor; the test thread plays the
// RT thread, and the malloc guard watches it during every engine call (never during the
// command-side work: creating candidates, posting requests, draining events).
#include "rotorlab/daemon/swap_engine.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <cmath>
#include <memory>
#include <vector>

#include "malloc_guard.hpp"
#include "rotorlab/daemon/controller_store.hpp"
#include "rotorlab/daemon/request_port.hpp"
#include "rotorlab/rt/crash_guard.hpp"

namespace rotorlab::daemon {
namespace {

constexpr const char* kThread = "swap-engine-ut";
// The numbers the tests assert are these settings, not typed again.
constexpr uint64_t kWindowCycles = 100;  // the rollback window
constexpr int kNanAfter = 5;             // "nan": good updates before its NaN
constexpr int kNanEarlyAfter = 2;        // "nan_early"
constexpr int kSegvAfter = 3;            // "segv"

host::RigShape Trms() {
  host::RigShape rig;
  rig.rig_name = "unit";
  rig.plant = "trms";
  rig.n_y = rig.n_r = rig.n_u = 2;
  rig.period_s = 0.001;
  rig.u_min = {-1, -1};
  rig.u_max = {1, 1};
  return rig;
}

config::Deployment Controllers() {
  return config::ParseDeployment(std::string(R"(
[rig]
name = "unit"
controller = "hold"
[controllers.hold]
plugin = "probe"
[controllers.hold2]
plugin = "probe_v2"
[controllers.nan]
plugin = "bad_nan"
params = { after = )") + std::to_string(kNanAfter) + R"( }
[controllers.nan_early]
plugin = "bad_nan"
params = { after = )" + std::to_string(kNanEarlyAfter) + R"( }
[controllers.segv]
plugin = "bad_segv"
params = { after = )" + std::to_string(kSegvAfter) + R"( }
[controllers.pid]
plugin = "trms_pid"
)",
                                 "swap-engine-test.toml");
}

// One engine with everything it talks to, driven cycle by cycle as the control loop drives it.
struct Bench {
  explicit Bench(const std::string& plugin_dir, const std::string& initial = "hold")
      : deployment(Controllers()), store(deployment, Trms(), {plugin_dir}), port(mailbox, events, {}) {
    SafetyLimits limits;
    limits.n_y = 2;
    supervisor = SafetySupervisor(limits);
    active = store.Create(*deployment.FindController(initial));
    SwapLimits swap;
    swap.window_cycles = kWindowCycles;
    engine = std::make_unique<SwapEngine>(Trms(), swap, supervisor, port, events, names, stats, timing, safe_u, active, names.Assign(initial));
  }

  // Command side: a candidate for a swap (shadow_cycles 0) or a shadow, posted.
  void PostSwap(const std::string& name, uint64_t shadow_cycles, bool shadow_only = false) {
    RtRequest r;
    r.kind = shadow_only ? RtRequest::Kind::kShadow : RtRequest::Kind::kSwap;
    r.candidate = store.Create(*deployment.FindController(name));
    r.candidate_slot = names.Assign(name);
    r.shadow_cycles = shadow_cycles;
    ASSERT_TRUE(mailbox.TryPost(r));
  }

  // RT side, guarded: one good cycle with measurement y; returns Step's verdict.
  bool Cycle(const std::vector<double>& y = {0.1, -0.2}) {
    ++cycle;
    rotorlab::testing::ArmMallocGuard(kThread);
    RtRequest request;
    if (!engine->busy() && port.Next(cycle, &request)) engine->Begin(cycle, request, true);
    const double r[2] = {0.0, 0.0};
    const rl_update_in in{cycle, 1e-3 * static_cast<double>(cycle), 1e-3, 1e-3, y.data(), r};
    const bool healthy = engine->Step(cycle, in, u_last, u);
    events.Flush();
    counts.push_back(rotorlab::testing::DisarmMallocGuard());
    if (healthy) std::copy_n(u, 2, u_last);
    return healthy;
  }

  // RT side, guarded, as the loop runs a cycle while a fault is latched: requests served, the
  // rig held at its safe output (Hold), no controller stepped.
  void HeldCycle() {
    ++cycle;
    rotorlab::testing::ArmMallocGuard(kThread);
    RtRequest request;
    if (!engine->busy() && port.Next(cycle, &request)) engine->Begin(cycle, request, true);
    engine->Hold(cycle, supervisor.latched());
    events.Flush();
    counts.push_back(rotorlab::testing::DisarmMallocGuard());
  }

  // Command side: the events since the last drain (retired instances destroyed, as the daemon does).
  std::vector<RtEvent> Drain() {
    std::vector<RtEvent> out;
    RtEvent e;
    while (events.TryPop(e)) {
      out.push_back(e);
      if (e.kind == RtEvent::Kind::kRetire) store.Destroy(e.instance);
      if (e.kind == RtEvent::Kind::kReleaseBlock) e.instance->ReleaseParams(e.block);
    }
    return out;
  }

  void ExpectNoAllocationsOrLocks() {
    for (size_t i = 0; i < counts.size(); ++i) rotorlab::testing::ExpectNoAllocationsOrLocks(counts[i], ("engine cycle " + std::to_string(i + 1)).c_str());
  }

  config::Deployment deployment;
  ControllerStore store;
  RtMailbox mailbox;
  RtEventQueue events;
  RequestPort port;
  ControllerNames names;
  LoopStats stats;
  LoopTiming timing;
  SafetySupervisor supervisor{SafetyLimits{}};
  double safe_u[2] = {0.0, 0.0};
  double u_last[2] = {0.3, -0.4};
  double u[ipc::kMaxChannels] = {};
  host::ControllerInstance* active = nullptr;
  std::unique_ptr<SwapEngine> engine;
  uint64_t cycle = 0;
  std::vector<rotorlab::testing::GuardCounts> counts;
};

class SwapEngineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    pthread_setname_np(pthread_self(), kThread);
    rt::InstallCrashGuard();
    rt::PrepareGuardedThread();
  }
};

// The positive control: the guard counts on this thread, so the zeros below mean something.
TEST_F(SwapEngineTest, TheGuardWatchesThisThread) {
  if (!rotorlab::testing::MallocGuardActive()) GTEST_SKIP() << "AddressSanitizer build: the guard does not interpose";
  rotorlab::testing::ArmMallocGuard(kThread);
  auto* leak_free = new std::vector<double>(64);
  delete leak_free;
  const auto counts = rotorlab::testing::DisarmMallocGuard();
  EXPECT_GE(counts.mallocs, 1u);
  EXPECT_GE(counts.frees, 1u);
}

TEST_F(SwapEngineTest, ASwapCommitsInTheCycleItIsTakenWithoutABump) {
  Bench b(ROTORLAB_TEST_PLUGIN_DIR);
  ASSERT_TRUE(b.Cycle());
  EXPECT_DOUBLE_EQ(b.u[0], 0.3) << "the probe holds its seed's last output";
  b.PostSwap("hold2", 0);
  ASSERT_TRUE(b.Cycle());
  RtReply reply;
  ASSERT_TRUE(b.mailbox.TryTakeReply(reply));
  EXPECT_EQ(reply.result, protocol::CommandResult::kOk);
  EXPECT_EQ(reply.effective_cycle, b.cycle) << "committed at the boundary it was taken at";
  EXPECT_STREQ(b.names.active(), "hold2");
  EXPECT_EQ(b.u[0], 0.3) << "bumpless: the new controller starts from the last output";
  EXPECT_EQ(b.u[1], -0.4);
  EXPECT_EQ(b.stats.swaps.load(), 1u);
  const uint64_t committed = b.cycle;
  for (uint64_t i = 0; i < kWindowCycles + 50; ++i) ASSERT_TRUE(b.Cycle());  // past the window
  const auto events = b.Drain();
  ASSERT_EQ(events.size(), 1u) << "the previous controller retired once its window closed";
  EXPECT_EQ(events[0].kind, RtEvent::Kind::kRetire);
  EXPECT_EQ(events[0].cycle, committed + kWindowCycles) << "at the window's end";
  b.ExpectNoAllocationsOrLocks();
}

TEST_F(SwapEngineTest, AFailingNewControllerIsRolledBackInTheSameCycle) {
  Bench b(ROTORLAB_TEST_PLUGIN_DIR);
  ASSERT_TRUE(b.Cycle());
  b.PostSwap("nan", 0);
  for (int i = 0; i < kNanAfter; ++i) ASSERT_TRUE(b.Cycle()) << i;  // its good updates
  EXPECT_STREQ(b.names.active(), "nan");
  ASSERT_TRUE(b.Cycle()) << "the next update is NaN: the previous controller answers in the same cycle";
  EXPECT_TRUE(std::isfinite(b.u[0]));
  EXPECT_STREQ(b.names.active(), "hold");
  EXPECT_EQ(b.stats.rollbacks.load(), 1u);
  EXPECT_FALSE(b.supervisor.latched()) << "inside the window a rollback is not a fault";
  const auto events = b.Drain();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, RtEvent::Kind::kRolledBack);
  EXPECT_EQ(events[0].reason, Fault::kNonFiniteOutput);
  EXPECT_EQ(events[0].cycle, b.cycle);
  EXPECT_EQ(events[1].kind, RtEvent::Kind::kRetire);
  b.ExpectNoAllocationsOrLocks();
}

TEST_F(SwapEngineTest, ACandidateThatFailsItsShadowIsRefusedAndNeverDrives) {
  Bench b(ROTORLAB_TEST_PLUGIN_DIR);
  ASSERT_TRUE(b.Cycle());
  b.PostSwap("nan_early", 10);
  RtReply reply;
  int cycles = 0;
  while (!b.mailbox.TryTakeReply(reply) && cycles < 20) {
    ASSERT_TRUE(b.Cycle());
    EXPECT_STREQ(b.names.active(), "hold") << "a shadow never drives the rig";
    ++cycles;
  }
  EXPECT_EQ(reply.result, protocol::CommandResult::kRefused);
  EXPECT_EQ(reply.reason, Fault::kNonFiniteOutput);
  EXPECT_EQ(reply.shadow_cycles, static_cast<uint64_t>(kNanEarlyAfter)) << "its good shadow cycles, then the NaN";
  EXPECT_STREQ(b.names.candidate(), "");
  EXPECT_EQ(b.stats.swaps.load(), 0u);
  b.ExpectNoAllocationsOrLocks();
}

TEST_F(SwapEngineTest, AShadowReportsTheDifferenceAndCommitsAfterIt) {
  Bench b(ROTORLAB_TEST_PLUGIN_DIR);
  ASSERT_TRUE(b.Cycle());
  b.PostSwap("hold2", 50);
  RtReply reply;
  while (!b.mailbox.TryTakeReply(reply)) ASSERT_TRUE(b.Cycle());
  EXPECT_EQ(reply.result, protocol::CommandResult::kOk);
  EXPECT_EQ(reply.shadow_cycles, 50u);
  EXPECT_EQ(reply.max_abs_diff[0], 0.0) << "both hold the same output";
  EXPECT_STREQ(b.names.active(), "hold2");
  EXPECT_EQ(reply.effective_cycle, b.cycle) << "committed at the boundary after the shadow's last cycle";
  b.ExpectNoAllocationsOrLocks();
}

TEST_F(SwapEngineTest, ACrashOutsideAWindowLatchesAndQuarantines) {
  Bench b(ROTORLAB_TEST_PLUGIN_DIR, "segv");
  for (int i = 0; i < kSegvAfter; ++i) ASSERT_TRUE(b.Cycle()) << i;
  EXPECT_FALSE(b.Cycle()) << "the next update writes through a null pointer: safe output";
  EXPECT_TRUE(b.supervisor.latched());
  EXPECT_EQ(b.supervisor.latched_fault().fault, Fault::kControllerCrash);
  EXPECT_TRUE(b.active->quarantined()) << "its code is never called again";
  // A reset is refused while the crashed controller is active; a swap away from it commits.
  RtRequest reset;
  reset.kind = RtRequest::Kind::kReset;
  ASSERT_TRUE(b.mailbox.TryPost(reset));
  b.HeldCycle();
  RtReply reply;
  ASSERT_TRUE(b.mailbox.TryTakeReply(reply));
  EXPECT_EQ(reply.result, protocol::CommandResult::kRefused);
  EXPECT_EQ(reply.persists, Fault::kControllerCrash);
  (void)b.Drain();
  b.PostSwap("hold", 0);
  b.HeldCycle();
  ASSERT_TRUE(b.mailbox.TryTakeReply(reply));
  EXPECT_EQ(reply.result, protocol::CommandResult::kOk) << "a swap commits while latched";
  EXPECT_EQ(reply.effective_cycle, b.cycle);
  EXPECT_STREQ(b.names.active(), "hold");
  const auto events = b.Drain();
  ASSERT_EQ(events.size(), 1u) << "the crashed controller goes at once: nothing to roll back to";
  EXPECT_EQ(events[0].kind, RtEvent::Kind::kRetire);
  b.ExpectNoAllocationsOrLocks();
}

TEST_F(SwapEngineTest, LiveParametersApplyAtABoundaryAndRollBack) {
  Bench b(ROTORLAB_PLUGIN_DIR, "pid");
  ASSERT_TRUE(b.Cycle());
  std::vector<Setting> gains = b.store.history("pid").back();
  gains.push_back({"kp_az", 3.0});
  RtRequest params;
  params.kind = RtRequest::Kind::kParams;
  params.block = b.active->PrepareParams(gains);
  ASSERT_TRUE(b.mailbox.TryPost(params));
  ASSERT_TRUE(b.Cycle());
  RtReply reply;
  ASSERT_TRUE(b.mailbox.TryTakeReply(reply));
  EXPECT_EQ(reply.result, protocol::CommandResult::kOk);
  EXPECT_EQ(reply.effective_cycle, b.cycle);
  // Inside the window, a bad measurement rolls the parameters back (the envelope is the judge).
  SafetyLimits tight;
  tight.n_y = 2;
  tight.y_max[0] = 0.5;
  b.supervisor = SafetySupervisor(tight);
  const uint64_t before = b.stats.rollbacks.load();
  (void)b.supervisor.CheckSensor(b.cycle + 1, true, true, 0, std::vector<double>{0.9, 0.0}.data(), 0);
  (void)b.Cycle({0.9, 0.0});
  EXPECT_EQ(b.stats.rollbacks.load(), before + 1);
  const auto events = b.Drain();
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events[0].kind, RtEvent::Kind::kParamsRolledBack);
  EXPECT_EQ(events[1].kind, RtEvent::Kind::kReleaseBlock);
  b.ExpectNoAllocationsOrLocks();
}

}  // namespace
}  // namespace rotorlab::daemon
