// Proof of RT safety (issue 4, docs/architecture.md §5): rotorlabd's executive runs in this process with the
// real trms_pid plugin against a real rotorlab-sim over the fixture's RouDi, and the malloc guard
// counts heap allocations, frees, mutex locks, rwlocks, semaphore calls, condition waits and page
// faults on the RT thread (by its name) over >= 10 000 cycles after a 1 000-cycle warm-up. Each
// must be zero (iceoryx's own publish/take locks are counted apart, and bounded). Then strace,
// attached to the RT thread alone for 5 000 more cycles, counts its system calls: only those of
// kAllowedSyscalls. A positive control (the bad_rt test plugin) is seen by every counter. Run once per timing mode (one iceoryx
// runtime per process: ctest runs this binary once with each filter).
#include <gtest/gtest.h>
#include <pthread.h>
#include <semaphore.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <ctime>
#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <thread>

#include "child_process.hpp"
#include "malloc_guard.hpp"
#include "syscall_trace.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/config/scenario.hpp"
#include "rotorlab/daemon/executive.hpp"
#include "rotorlab/plants/deployment_plant.hpp"
#include "rotorlab/config/variant.hpp"

using rotorlab::testing::ChildProcess;

namespace {
const std::string kBin = ROTORLAB_BIN_DIR;
constexpr uint64_t kWarmup = 1000;
constexpr uint64_t kMeasured = 10000;
constexpr uint64_t kTraced = 5000;  // cycles under strace, after the guarded ones
constexpr double kMaxRunS = 240.0;   // a run that hangs ends here; a good one is stopped by the test
void* volatile g_sink = nullptr;
double* volatile g_double_sink = nullptr;

void WaitForCycle(const rotorlab::daemon::Executive& e, uint64_t cycle, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (e.stats().cycle.load() < cycle && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

// A shipped deployment's controller in lockstep, as the experiment runner derives it (its own rig
// name): the deployment file RunGuarded runs.
std::string ShippedInLockstep(const std::string& dir, const std::string& base_config, const std::string& controller, const std::string& rig) {
  const std::string config_path = std::string(ROTORLAB_SOURCE_DIR) + "/config/" + base_config;
  const auto base = rotorlab::config::LoadDeployment(config_path);
  const double seconds = static_cast<double>(kWarmup + kMeasured + kTraced + 3000) / base.executive.rate_hz;
  const std::string text = "[experiment]\nconfig = \"" + config_path + "\"\ncontroller = \"" + controller + "\"\nduration_s = " + std::to_string(seconds) + "\n";
  const auto scenario = rotorlab::config::ParseScenario(text, dir + "/scenario.toml");
  const auto plant = rotorlab::plants::MakeDeploymentPlant(base);
  const std::vector<std::string_view> outputs(plant->output_names().begin(), plant->output_names().end());
  const std::string path = dir + "/rig.toml";
  std::ofstream(path) << rotorlab::config::ExperimentDeployment(scenario, outputs, rig);
  return path;
}

// What a guarded run saw on the RT thread.
struct GuardedRun {
  rotorlab::testing::GuardCounts counts{};
  std::map<std::string, uint64_t> syscalls;  ///< strace's calls per system call over the measured cycles
  bool traced = false;                       ///< strace attached to the RT thread
  uint64_t measured = 0, controlled = 0, stale = 0;
  uint64_t traced_cycles = 0;
  uint64_t window_cycles = 0;  ///< an upper bound of the cycles inside the guarded window
};

// The system calls the RT thread may make (docs/architecture.md §5): the timer's absolute sleep,
// and the futex behind iceoryx's semaphores (a publish wakes a waiting subscriber; the lockstep
// wait for a sample), whose callers the guard counts apart; restart_syscall is the kernel resuming
// such a wait that strace's attach interrupted. Nothing else: no mmap, no write, no clock read
// that leaves the vDSO.
const std::set<std::string> kAllowedSyscalls{"clock_nanosleep", "futex", "restart_syscall"};

struct GuardOptions {
  std::string controller;  ///< a controller of the file, run in lockstep (ShippedInLockstep); "" = the file itself
  std::string plugin_dir = std::string(ROTORLAB_BIN_DIR) + "/../lib/rotorlab/plugins";
  std::vector<std::pair<std::string, std::string>> variant;  ///< more keys for the file itself
  std::string append_toml;
};

GuardOptions Shipped(const std::string& controller) {
  GuardOptions o;
  o.controller = controller;
  return o;
}

// base_config: a file of config/; with options.controller, that controller of it in lockstep
// (ShippedInLockstep), else the file itself.
GuardedRun RunGuarded(const std::string& base_config, const std::string& tag, int domain, const GuardOptions& o = {}) {
  GuardedRun run;
  const std::string dir = rotorlab::testing::MakeScratchDir("rt-safety-" + tag);
  const std::string rig = "it-rtsafe-" + tag + "-" + std::to_string(getpid());
  std::string config;
  if (o.controller.empty()) {
    const auto source = std::string(ROTORLAB_SOURCE_DIR) + "/config/" + base_config;
    auto keys = o.variant;
    keys.push_back({"rig.name", "\"" + rig + "\""});
    keys.push_back({"dds.domain", std::to_string(domain)});
    config = rotorlab::config::WriteDeploymentVariant(source, dir + "/rig.toml", keys, o.append_toml);
  } else {
    config = ShippedInLockstep(dir, base_config, o.controller, rig);
  }
  rotorlab::daemon::ExecutiveOptions options;
  options.plugin_dir = o.plugin_dir;
  options.duration_s = kMaxRunS;
  options.dds_domain = domain;
  auto executive = std::make_unique<rotorlab::daemon::Executive>(rotorlab::config::LoadDeployment(config), options);
  ChildProcess sim({kBin + "/rotorlab-sim", "--config", config}, dir + "/sim.out", dir + "/sim.err");
  int exit_code = -1;
  std::thread runner([&] { exit_code = executive->Run(); });

  WaitForCycle(*executive, kWarmup, 30.0);
  EXPECT_GE(executive->stats().cycle.load(), kWarmup) << sim.Stderr();
  if (!o.controller.empty()) {
    EXPECT_EQ(executive->active_controller(), o.controller);
  }
  const uint64_t samples_before = executive->stats().sensor_samples.load();
  const uint64_t stale_before = executive->stats().stale_cycles.load();
  const uint64_t before_arm = executive->stats().cycle.load();
  rotorlab::testing::ArmMallocGuard(rotorlab::daemon::Executive::kRtThreadName);
  const uint64_t armed_at = executive->stats().cycle.load();
  // Until kMeasured cycles have run and the plugin has updated on fresh samples in kMeasured of
  // them: under load a timer-mode loop sees stale cycles too, which are guarded as well.
  const auto guard_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  while ((executive->stats().cycle.load() < armed_at + kMeasured || executive->stats().sensor_samples.load() < samples_before + kMeasured) &&
         std::chrono::steady_clock::now() < guard_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  run.counts = rotorlab::testing::DisarmMallocGuard();
  const uint64_t after_disarm = executive->stats().cycle.load();
  run.measured = after_disarm - armed_at;
  // Every cycle that can have run, even in part, while the guard was armed (this thread may be
  // preempted between arming and reading the cycle, and a lockstep loop runs several per ms).
  run.window_cycles = after_disarm - before_arm + 1;
  run.controlled = executive->stats().sensor_samples.load() - samples_before;
  run.stale = executive->stats().stale_cycles.load() - stale_before;
  // Then the system calls, in a window of their own: ptrace stops the thread at each call (the
  // guard's counts are not taken under it), and the guard's own name check is a prctl.
  const pid_t rt_tid = rotorlab::testing::FindThread(rotorlab::daemon::Executive::kRtThreadName);
  EXPECT_NE(rt_tid, 0) << "no thread named " << rotorlab::daemon::Executive::kRtThreadName;
  {
    rotorlab::testing::SyscallTrace trace(rt_tid, dir);
    run.traced = trace.attached();
    EXPECT_TRUE(run.traced) << "strace did not attach to the RT thread: " << trace.Stderr();
    const uint64_t traced_at = executive->stats().cycle.load();
    WaitForCycle(*executive, traced_at + kTraced, 60.0);
    run.syscalls = trace.Stop();
    run.traced_cycles = executive->stats().cycle.load() - traced_at;
  }
  // The run ends when the windows are done, not at a duration: a lossless lockstep loop waits up
  // to 10 s for a telemetry reader that this test does not have, and a loaded machine is slow to
  // attach strace. max_s only bounds a run that hangs.
  rotorlab::protocol::CommandRequest stop;
  stop.verb = rotorlab::protocol::Verb::kStop;
  (void)executive->Submit(stop);
  runner.join();
  EXPECT_EQ(exit_code, 0);
  std::string syscalls;
  for (const auto& [name, calls] : run.syscalls) syscalls += (syscalls.empty() ? "" : ", ") + name + " " + std::to_string(calls);
  const auto& counts = run.counts;
  std::printf("%s: %llu cycles guarded (%llu with fresh samples, %llu stale): %llu mallocs, %llu frees, %llu mutex locks, %llu rwlocks, "
              "%llu semaphore calls, %llu condition waits, %llu minor and %llu major page faults; %llu mutex locks and %llu semaphore calls "
              "inside iceoryx publish/take (%.2f locks per cycle); system calls over %llu more cycles: %s\n",
              tag.c_str(), static_cast<unsigned long long>(run.measured), static_cast<unsigned long long>(run.controlled),
              static_cast<unsigned long long>(run.stale), static_cast<unsigned long long>(counts.mallocs), static_cast<unsigned long long>(counts.frees),
              static_cast<unsigned long long>(counts.mutex_locks), static_cast<unsigned long long>(counts.rwlocks),
              static_cast<unsigned long long>(counts.semaphore_ops), static_cast<unsigned long long>(counts.condition_waits),
              static_cast<unsigned long long>(counts.minor_faults), static_cast<unsigned long long>(counts.major_faults),
              static_cast<unsigned long long>(counts.iceoryx_mutex_locks), static_cast<unsigned long long>(counts.iceoryx_semaphore_ops),
              static_cast<double>(counts.iceoryx_mutex_locks) / static_cast<double>(std::max<uint64_t>(run.measured, 1)),
              static_cast<unsigned long long>(run.traced_cycles), syscalls.empty() ? "none" : syscalls.c_str());
  sim.Signal(SIGTERM);
  (void)sim.WaitFor(5.0);
  return run;
}

// A shipped controller's run: every counter zero, system calls only from the allow-list.
void ExpectRtSafe(const GuardedRun& run) {
  EXPECT_GE(run.measured, kMeasured);
  EXPECT_GE(run.controlled, kMeasured) << "the plugin must have updated on fresh samples in " << kMeasured << " guarded cycles";
  rotorlab::testing::ExpectNoAllocationsOrLocks(run.counts, "the RT thread");
  // Memory locked and prefaulted at start: after the warm-up the RT thread takes no page fault.
  rotorlab::testing::ExpectNoPageFaults(run.counts, "the RT thread");
  // iceoryx 2.0.3 locks its port mutex inside publish and take (docs/architecture.md §5 permits those calls):
  // one publish and two takes per cycle. Bounded, so that nothing creeps in behind it.
  if (rotorlab::testing::MallocGuardActive()) {
    EXPECT_LE(run.counts.iceoryx_mutex_locks, 3 * run.window_cycles);
  }
  EXPECT_TRUE(run.traced);
  EXPECT_GE(run.traced_cycles, kTraced);
  for (const auto& [name, calls] : run.syscalls) {
    EXPECT_TRUE(kAllowedSyscalls.count(name) == 1) << "the RT thread called " << name << " " << calls << " times";
  }
}

}  // namespace

// The guard itself must see what it is there to see, or its zeros mean nothing: a probe thread
// allocates, frees, locks a mutex and an rwlock, posts and waits on a semaphore, waits on a
// condition variable and touches fresh pages, and every counter sees it; another thread's
// allocations are not counted.
TEST(MallocGuard, EveryCounterSeesTheNamedThread) {
  if (!rotorlab::testing::MallocGuardActive()) GTEST_SKIP() << "AddressSanitizer build: the guard does not interpose malloc";
  constexpr size_t kPages = 16;
  std::atomic<int> phase{0};  // 0 named, 1 armed: go, 2 done, 3 disarmed: exit
  std::mutex m;
  std::thread probe([&] {
    pthread_setname_np(pthread_self(), "guard-probe");
    phase.store(0);
    while (phase.load() != 1) std::this_thread::yield();
    g_sink = std::malloc(64);  // through a volatile global: the pair cannot be elided
    std::free(g_sink);
    g_double_sink = new double(2.0);
    delete g_double_sink;
    { std::lock_guard<std::mutex> lock(m); }
    pthread_rwlock_t rw = PTHREAD_RWLOCK_INITIALIZER;
    pthread_rwlock_rdlock(&rw);
    pthread_rwlock_unlock(&rw);
    sem_t sem;
    sem_init(&sem, 0, 0);
    sem_post(&sem);
    sem_wait(&sem);
    sem_destroy(&sem);
    pthread_mutex_t cm = PTHREAD_MUTEX_INITIALIZER;
    pthread_cond_t cv = PTHREAD_COND_INITIALIZER;
    timespec past{};
    clock_gettime(CLOCK_REALTIME, &past);
    pthread_mutex_lock(&cm);
    (void)pthread_cond_timedwait(&cv, &cm, &past);  // times out at once
    pthread_mutex_unlock(&cm);
    const long page = sysconf(_SC_PAGESIZE);
    auto* fresh = static_cast<volatile char*>(mmap(nullptr, kPages * static_cast<size_t>(page), PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
    for (size_t i = 0; i < kPages; ++i) fresh[i * static_cast<size_t>(page)] = 1;  // a fault per page
    munmap(const_cast<char*>(fresh), kPages * static_cast<size_t>(page));
    phase.store(2);
    while (phase.load() != 3) std::this_thread::yield();
  });
  while (true) {  // until the probe has its name
    char name[16] = {};
    pthread_getname_np(probe.native_handle(), name, sizeof name);
    if (std::string(name) == "guard-probe") break;
    std::this_thread::yield();
  }
  rotorlab::testing::ArmMallocGuard("guard-probe");
  std::thread other([] { delete new int(1); });  // another thread: not counted
  other.join();
  phase.store(1);
  while (phase.load() != 2) std::this_thread::yield();
  const auto counts = rotorlab::testing::DisarmMallocGuard();
  phase.store(3);
  probe.join();
  EXPECT_EQ(counts.mallocs, 2u);
  EXPECT_GE(counts.frees, 2u);
  EXPECT_GE(counts.mutex_locks, 2u);  // the std::mutex and the condition's mutex
  EXPECT_EQ(counts.iceoryx_mutex_locks, 0u);
  EXPECT_EQ(counts.rwlocks, 1u);
  EXPECT_EQ(counts.semaphore_ops, 2u);
  EXPECT_EQ(counts.iceoryx_semaphore_ops, 0u);
  EXPECT_EQ(counts.condition_waits, 1u);
  ASSERT_TRUE(counts.faults_known);
  EXPECT_GE(counts.minor_faults, kPages);
  std::printf("positive control: %llu mallocs, %llu frees, %llu mutex locks, %llu rwlocks, %llu semaphore calls, %llu condition waits, "
              "%llu minor and %llu major page faults\n",
              static_cast<unsigned long long>(counts.mallocs), static_cast<unsigned long long>(counts.frees),
              static_cast<unsigned long long>(counts.mutex_locks), static_cast<unsigned long long>(counts.rwlocks),
              static_cast<unsigned long long>(counts.semaphore_ops), static_cast<unsigned long long>(counts.condition_waits),
              static_cast<unsigned long long>(counts.minor_faults), static_cast<unsigned long long>(counts.major_faults));
}

TEST(RtSafety, TimerModeNoAllocationNoLock) { ExpectRtSafe(RunGuarded("trms-sim.toml", "timer", 44)); }

TEST(RtSafety, LockstepModeNoAllocationNoLock) { ExpectRtSafe(RunGuarded("trms-lockstep.toml", "lockstep", 45)); }

// Every shipped controller's update on the stack under the same guard (each in its own process:
// one iceoryx runtime per process; ctest runs one filter each).
TEST(RtSafetyShipped, PidC) { ExpectRtSafe(RunGuarded("trms-sim.toml", "pid-c", 47, Shipped("pid_c"))); }
TEST(RtSafetyShipped, Lqg) { ExpectRtSafe(RunGuarded("trms-lqg.toml", "lqg", 47, Shipped("lqg"))); }
TEST(RtSafetyShipped, FlcT1) { ExpectRtSafe(RunGuarded("trms-t1.toml", "flc-t1", 47, Shipped("flc_t1"))); }
TEST(RtSafetyShipped, FlcIt2) { ExpectRtSafe(RunGuarded("trms-it2.toml", "flc-it2", 47, Shipped("flc_it2"))); }
TEST(RtSafetyShipped, LmnHinf) { ExpectRtSafe(RunGuarded("ce150-lmn.toml", "lmn-hinf", 47, Shipped("lmn_hinf"))); }
TEST(RtSafetyShipped, QuadPid) { ExpectRtSafe(RunGuarded("quad-pid.toml", "quad-pid", 47, Shipped("pid"))); }  // the quad_pid plugin
TEST(RtSafetyShipped, OpenLoop) { ExpectRtSafe(RunGuarded("trms-sim.toml", "open-loop", 47, Shipped("open_loop"))); }

// The positive control on the stack: the bad_rt test plugin, active on the RT thread, does each
// forbidden thing every update, and every counter and the system-call trace see it. If the guard
// watched the wrong thread, or strace another one, this would read zeros and fail.
TEST(RtSafetyPositiveControl, AMisbehavingPluginIsSeenByEveryCounter) {
  const std::string plugins = rotorlab::testing::MakeScratchDir("rt-safety-plugins");
  for (const std::string& file : {std::string(ROTORLAB_TEST_PLUGIN_DIR) + "/librotorlab_bad_rt.so",
                                 std::string(ROTORLAB_BIN_DIR) + "/../lib/rotorlab/plugins/librotorlab_trms_pid.so"}) {
    std::filesystem::copy_file(file, plugins + "/" + std::filesystem::path(file).filename().string());
  }
  GuardOptions o;
  o.plugin_dir = plugins;
  // Each of its system calls stops at strace, which runs at normal priority: in one CI run an
  // update took over 100 ms (two RT rigs of other tests on the CPUs), the hang guard interrupted
  // it and the trace then saw the safe output's cycles. The guards' limits are not what is tested
  // here: a second for each.
  o.variant = {{"rig.controller", "\"bad_rt\""}, {"executive.controller_budget_us", "1000000.0"}, {"safety.hang_ms", "1000.0"}};
  o.append_toml = "[controllers.bad_rt]\nplugin = \"bad_rt\"\n[controllers.bad_rt.params]\nafter = 0\n";
  const GuardedRun run = RunGuarded("trms-lockstep.toml", "positive", 46, o);
  // Once per update, and the counting window's edges cut one or two updates off: 90 % of the cycles.
  const uint64_t most = run.measured * 9 / 10, most_traced = run.traced_cycles * 9 / 10;
  if (rotorlab::testing::MallocGuardActive()) {
    EXPECT_GE(run.counts.mallocs, most);
    EXPECT_GE(run.counts.frees, most);
    EXPECT_GE(run.counts.mutex_locks, most);
    EXPECT_GE(run.counts.rwlocks, most);
    EXPECT_GE(run.counts.semaphore_ops, 2 * most);
    EXPECT_GE(run.counts.condition_waits, most);
  }
  ASSERT_TRUE(run.counts.faults_known);
  EXPECT_GE(run.counts.minor_faults, most);
  for (const char* call : {"mmap", "munmap", "getppid"}) {
    EXPECT_GE(run.syscalls.count(call) ? run.syscalls.at(call) : 0, most_traced) << call;
  }
}
