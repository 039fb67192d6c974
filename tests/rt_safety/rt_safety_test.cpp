// Proof of RT safety (issue 4, design.md §5): rotorlabd's executive runs in this process with the
// real trms_pid plugin against a real rotorlab-sim over the fixture's RouDi, and the malloc guard
// counts heap allocations, frees and mutex locks on the RT thread (by its name) over >= 10 000
// cycles after a 1 000-cycle warm-up. Each must be zero. Run once per timing mode (one iceoryx
// runtime per process: ctest runs this binary once with each filter).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <thread>

#include "child_process.hpp"
#include "malloc_guard.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/daemon/executive.hpp"

using rotorlab::testing::ChildProcess;

namespace {
const std::string kBin = ROTORLAB_BIN_DIR;
constexpr uint64_t kWarmup = 1000;
constexpr uint64_t kMeasured = 10000;
void* volatile g_sink = nullptr;
double* volatile g_double_sink = nullptr;

void WaitForCycle(const rotorlab::daemon::Executive& e, uint64_t cycle, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (e.stats().cycle.load() < cycle && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

void RunGuarded(const std::string& base_config, const std::string& tag, int domain, double duration_s) {
  const std::string dir = rotorlab::testing::MakeScratchDir("rt-safety-" + tag);
  const std::string rig = "it-rtsafe-" + tag + "-" + std::to_string(getpid());
  const auto source = std::string(ROTORLAB_SOURCE_DIR) + "/config/" + base_config;
  const std::string rig_line = base_config == "trms-sim.toml" ? "name = \"trms\"" : "name = \"trms-lockstep\"";
  const std::string config = rotorlab::testing::WriteVariant(source, dir + "/rig.toml",
                                                             {{rig_line, "name = \"" + rig + "\""}, {"domain = 0", "domain = " + std::to_string(domain)}});
  rotorlab::daemon::ExecutiveOptions options;
  options.plugin_dir = std::string(ROTORLAB_BIN_DIR) + "/../lib/rotorlab/plugins";
  options.duration_s = duration_s;
  auto executive = std::make_unique<rotorlab::daemon::Executive>(rotorlab::config::LoadDeployment(config), options);
  ChildProcess sim({kBin + "/rotorlab-sim", "--config", config}, dir + "/sim.out", dir + "/sim.err");
  int exit_code = -1;
  std::thread runner([&] { exit_code = executive->Run(); });

  WaitForCycle(*executive, kWarmup, 30.0);
  ASSERT_GE(executive->stats().cycle.load(), kWarmup) << sim.Stderr();
  const uint64_t samples_before = executive->stats().sensor_samples.load();
  const uint64_t stale_before = executive->stats().stale_cycles.load();
  rotorlab::testing::ArmMallocGuard(rotorlab::daemon::Executive::kRtThreadName);
  const uint64_t armed_at = executive->stats().cycle.load();
  WaitForCycle(*executive, armed_at + kMeasured, 60.0);
  const auto counts = rotorlab::testing::DisarmMallocGuard();
  const uint64_t measured = executive->stats().cycle.load() - armed_at;
  const uint64_t controlled = executive->stats().sensor_samples.load() - samples_before;
  const uint64_t stale = executive->stats().stale_cycles.load() - stale_before;
  runner.join();
  EXPECT_EQ(exit_code, 0);

  EXPECT_GE(measured, kMeasured);
  EXPECT_GE(controlled, measured * 9 / 10) << "the plugin must be active, on fresh samples, most of the time";
  // iceoryx 2.0.3 locks its port mutex inside publish and take (design.md §5 permits those calls):
  // one publish and two takes per cycle. Bounded, so that nothing creeps in behind it.
  rotorlab::testing::ExpectNoAllocationsOrLocks(counts, "the RT thread");
  if (rotorlab::testing::MallocGuardActive()) {
    EXPECT_LE(counts.iceoryx_mutex_locks, 3 * measured + 3);
  }
  std::printf("%s: %llu cycles guarded (%llu with fresh samples, %llu stale): %llu mallocs, %llu frees, %llu mutex locks; "
              "%llu inside iceoryx publish/take (%.2f per cycle)\n",
              tag.c_str(), static_cast<unsigned long long>(measured), static_cast<unsigned long long>(controlled),
              static_cast<unsigned long long>(stale), static_cast<unsigned long long>(counts.mallocs), static_cast<unsigned long long>(counts.frees),
              static_cast<unsigned long long>(counts.mutex_locks), static_cast<unsigned long long>(counts.iceoryx_mutex_locks),
              static_cast<double>(counts.iceoryx_mutex_locks) / static_cast<double>(measured));
  sim.Signal(SIGTERM);
  (void)sim.WaitFor(5.0);
}

}  // namespace

// The guard itself must see what it is there to see, or its zeros mean nothing.
TEST(MallocGuard, CountsAllocationsAndLocksOnTheNamedThread) {
  if (!rotorlab::testing::MallocGuardActive()) GTEST_SKIP() << "AddressSanitizer build: the guard does not interpose malloc";
  rotorlab::testing::ArmMallocGuard("guard-probe");
  std::mutex m;
  std::thread other([] { delete new int(1); });  // another thread: not counted
  other.join();
  std::thread probe([&m] {
    pthread_setname_np(pthread_self(), "guard-probe");
    g_sink = std::malloc(64);  // through a volatile global: the pair cannot be elided
    std::free(g_sink);
    g_double_sink = new double(2.0);
    delete g_double_sink;
    std::lock_guard<std::mutex> lock(m);
  });
  probe.join();
  const auto counts = rotorlab::testing::DisarmMallocGuard();
  EXPECT_EQ(counts.mallocs, 2u);
  EXPECT_GE(counts.frees, 2u);  // and what the thread's exit frees
  EXPECT_GE(counts.mutex_locks, 1u);
  EXPECT_EQ(counts.iceoryx_mutex_locks, 0u);
}

TEST(RtSafety, TimerModeNoAllocationNoLock) { RunGuarded("trms-sim.toml", "timer", 44, 14.0); }

TEST(RtSafety, LockstepModeNoAllocationNoLock) { RunGuarded("trms-lockstep.toml", "lockstep", 45, 3.0); }
