// Fault injection on the real stack (issue 10): processes killed, stopped and restarted,
// misbehaving controllers, the simulator's sensor faults, a frozen monitor, a crashing commander,
// a command flood, CPU load, and 10 000 swaps under load. Each test asserts what must hold and
// prints its figures ("[ figure ] ..."). The RouDi test (kill -9 of RouDi, leftover shared memory
// after a power loss) needs the machine's RouDi to itself: its own ctest entry, run alone after
// the shared RouDi is gone.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <map>
#include <string>
#include <thread>

#include "fault_support.hpp"
#include "lockstep_stack.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/ipc/dds.hpp"
#include "rotorlab/protocol/verbs.hpp"
#include "sim_log_reader.hpp"

#include <filesystem>
#include "rotorlab/config/variant.hpp"

namespace rotorlab::fault {
namespace {

// An envelope wider than the TRMS's mechanical stops (docs/plants.md): for tests whose rig swings
// or wanders for reasons of their own, so that the default envelope does not latch a fault there.
const std::vector<std::pair<std::string, std::string>> kEnvelopeBeyondStops{{"rig.output_min", "[-3.0, -1.6]"}, {"rig.output_max", "[3.0, 1.1]"}};

TEST(Fault, KillingTheSimulatorRepeatedlyLatchesTheSafeOutputUntilAReset) {
  Rig rig("killsim", 70);
  rig.Start();
  const auto d = rig.deployment();
  const double timeout_cycles = d.executive.sensor_timeout_ms * 1e-3 * d.executive.rate_hz;
  for (int round = 1; round <= 3; ++round) {
    const auto t_kill = std::chrono::steady_clock::now();
    rig.sim().Signal(SIGKILL);
    (void)rig.sim().WaitFor(5.0);
    // The supervisor's transition: "cycle N: sensor_stale -> safe output (last fresh sensor sample at cycle M)".
    std::vector<std::string> stale;
    ASSERT_TRUE(WaitUntil([&] { return (stale = LogLines(rig.DaemonLog(), "sensor_stale -> safe output")).size() >= static_cast<size_t>(round); }, 5.0))
        << rig.DaemonLog();
    const std::string& line = stale[static_cast<size_t>(round) - 1];
    const uint64_t safe_at = CycleOf(line);
    const uint64_t last_fresh = std::stoull(line.substr(line.find("at cycle ") + 9));
    ASSERT_TRUE(WaitUntil([&] { return rig.Latched() == "sensor_stale"; }, 5.0)) << rig.Status();
    const double latched_after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_kill).count();
    std::printf("[ figure ] round %d: last fresh sample at cycle %llu, safe output from cycle %llu (%llu cycles later; timeout %g); latched within %.2f s\n",
                round, static_cast<unsigned long long>(last_fresh), static_cast<unsigned long long>(safe_at),
                static_cast<unsigned long long>(safe_at - last_fresh), timeout_cycles, latched_after_s);
    EXPECT_LE(static_cast<double>(safe_at - last_fresh), timeout_cycles + 2) << "safe output within 2 cycles of staleness";
    EXPECT_TRUE(rig.daemon().running()) << "the daemon never exits";

    // The simulator comes back: fresh samples, but the fault stays latched until a reset.
    rig.StartSim();
    ASSERT_TRUE(WaitUntil([&] { return Number(rig.Status(), "sensor_samples").value_or(0) > 0 && rig.sim().running(); }, 10.0));
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    const std::string latched = rig.Status();
    EXPECT_EQ(Text(latched, "safety"), "fault") << latched;
    EXPECT_EQ(Text(latched, "latched_fault"), "sensor_stale") << latched;
    const auto [rc, reply] = rig.Cli({"reset"});
    EXPECT_EQ(rc, 0) << reply;
    EXPECT_NE(reply.find("fault sensor_stale cleared"), std::string::npos) << reply;
    ASSERT_TRUE(WaitUntil([&] { return rig.Safety() == "ok"; }, 5.0)) << rig.Status();
  }
  EXPECT_EQ(Number(rig.Status(), "faults").value_or(0), 3.0);
}

TEST(Fault, StoppingTheDaemonLeavesTheRigToTheSimulatorsCommandTimeout) {
  Rig rig("stopd", 71);
  rig.Start();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // 0.6 s: longer than the simulator's 100 ms command timeout, shorter than RouDi's 1.5 s
  // keep-alive (beyond which RouDi declares the daemon dead: docs/reliability.md).
  rig.daemon().Signal(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  rig.daemon().Signal(SIGCONT);
  ASSERT_TRUE(WaitUntil([&] { return rig.Safety() == "ok"; }, 5.0)) << rig.Status();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_TRUE(rig.daemon().running());
  rig.sim().Signal(SIGTERM);
  ASSERT_EQ(rig.sim().WaitFor(10.0), 0);
  const std::string summary = rig.sim().Stdout();
  EXPECT_GE(Number(summary, "command_timeouts").value_or(0), 1.0) << summary;
  // In the simulator's log: the last command held, then the safe output (0, 0) for the rest of
  // the stop. The hold is the command timeout.
  const auto log = rotorlab::testing::ReadSimLog(rig.sim_log());
  size_t best_start = 0, best_len = 0;
  for (size_t k = 0; k < log.rows.size();) {
    size_t j = k;
    while (j < log.rows.size() && log.At(j, "u_main") == 0.0 && log.At(j, "u_tail") == 0.0) ++j;
    if (j - k > best_len) {
      best_len = j - k;
      best_start = k;
    }
    k = j + 1;
  }
  ASSERT_GT(best_len, 300U) << "the safe output while the daemon was stopped";
  size_t held = 0;
  for (size_t k = best_start - 1; k > 0 && log.At(k, "u_main") == log.At(best_start - 1, "u_main") && log.At(k, "u_tail") == log.At(best_start - 1, "u_tail"); --k) ++held;
  std::printf("[ figure ] daemon stopped 0.6 s: the last command held %zu periods, then the safe output for %zu periods; daemon resumed\n", held, best_len);
  const auto d = rig.deployment();
  const double timeout_periods = d.sim.command_timeout_ms * 1e-3 * d.sim.rate_hz;
  EXPECT_LE(static_cast<double>(held), timeout_periods + 2) << "the simulator's command timeout makes the rig safe";
  // No lower bound: the timeout is wall time and the log counts sample periods, of which a
  // stalled VM has fewer in 100 ms (a clean-clone CI run saw 79).
  EXPECT_GE(held, 1U);
}

struct Misbehaviour {
  const char* controller;
  const char* fault;
};

TEST(Fault, ControllersThatThrowReturnNanHangOrCrashAreCaughtAndTheDaemonLives) {
  constexpr uint64_t kGoodUpdates = 1000;  // each misbehaves at update kGoodUpdates + 1
  std::string extra;
  for (const char* kind : {"bad_throw", "bad_nan", "bad_hang", "bad_segv", "bad_abort"}) {
    extra += std::string("[controllers.") + kind + "]\nplugin = \"" + kind + "\"\n[controllers." + kind + ".params]\nafter = " + std::to_string(kGoodUpdates) + "\n";
  }
  extra += "[controllers.early_segv]\nplugin = \"bad_segv\"\n[controllers.early_segv.params]\nafter = 10\n";
  // Each misbehaviour ends with the motors off and the beam swinging freely about its rest, and
  // the test resets at once: an envelope beyond the stops keeps that swing (the default envelope's
  // business, tested in deployment_plant_test and commands_cli_test) out of this test of controllers.
  Rig rig("plugins", 72, extra, kEnvelopeBeyondStops);
  rig.Start();
  for (const Misbehaviour m : {Misbehaviour{"bad_throw", "controller_error"}, Misbehaviour{"bad_nan", "non_finite_output"},
                               Misbehaviour{"bad_hang", "controller_hang"}, Misbehaviour{"bad_segv", "controller_crash"},
                               Misbehaviour{"bad_abort", "controller_crash"}}) {
    const auto [rc, swap] = rig.Cli({"swap", m.controller});
    ASSERT_EQ(rc, 0) << swap;
    const auto effective = static_cast<uint64_t>(Number(swap, "effective_cycle").value_or(0));
    std::string st;
    ASSERT_TRUE(WaitUntil([&] { return Text(st = rig.Status(), "latched_fault") == m.fault; }, 10.0)) << m.controller << ": " << st << rig.DaemonLog();
    const auto at = static_cast<uint64_t>(Number(st, "latched_cycle").value_or(0));
    std::printf("[ figure ] %-9s -> %-17s latched at cycle %llu, %llu cycles after the swap (misbehaves at update %llu): %s\n", m.controller, m.fault,
                static_cast<unsigned long long>(at), static_cast<unsigned long long>(at - effective), static_cast<unsigned long long>(kGoodUpdates + 1),
                Text(st, "latched_detail").c_str());
    EXPECT_EQ(at, effective + kGoodUpdates) << "found, and the safe output applied, in the cycle it misbehaved (update 1 is at the swap's cycle)";
    EXPECT_EQ(Text(st, "safety"), "fault");
    ASSERT_TRUE(rig.daemon().running()) << rig.DaemonLog();
    // A reset alone is refused while the crashed controller is the active one (quarantined).
    if (std::string(m.fault) == "controller_crash" || std::string(m.fault) == "controller_hang") {
      const auto [rc_refused, refused] = rig.Cli({"reset"});
      EXPECT_EQ(rc_refused, 4) << refused;
    }
    // Away from it, then the reset: the rig is controlled again.
    const auto [rc_back, back] = rig.Cli({"swap", "pid"});
    EXPECT_EQ(rc_back, 0) << back;
    const auto [rc_reset, reset] = rig.Cli({"reset"});
    EXPECT_EQ(rc_reset, 0) << reset;
    ASSERT_TRUE(WaitUntil([&] { return rig.Safety() == "ok"; }, 5.0)) << rig.Status();
  }
  // Inside the rollback window a crash rolls back to the previous controller in the same cycle:
  // no latched fault, the rig never without a controller.
  const uint64_t rollbacks = static_cast<uint64_t>(Number(rig.Status(), "rollbacks").value_or(0));
  const auto [rc, swap] = rig.Cli({"swap", "early_segv"});
  ASSERT_EQ(rc, 0) << swap;
  std::string st;
  ASSERT_TRUE(WaitUntil([&] { return Number(st = rig.Status(), "rollbacks").value_or(0) > static_cast<double>(rollbacks); }, 10.0)) << st;
  EXPECT_EQ(Text(st, "fault"), "controller_crash") << st;
  EXPECT_EQ(Text(st, "latched_fault"), "") << st;
  EXPECT_EQ(Text(st, "safety"), "ok") << st;
  EXPECT_EQ(Text(st, "controller"), "pid") << st;
  const auto rolled = LogLines(rig.DaemonLog(), "rolled back (controller_crash)");
  ASSERT_FALSE(rolled.empty()) << rig.DaemonLog();
  std::printf("[ figure ] early_segv inside the window: %s\n", rolled.back().c_str());
  EXPECT_TRUE(rig.daemon().running());
}

// The simulator's sensor faults, in lockstep (reproducible): what the supervisor sees and what it
// cannot. Each kind runs on its own; the fault starts at 2 s, at sample 2000, the daemon's cycle 2001.
TEST(Fault, EverySensorFaultTypeOfTheSimulator) {
  struct Case {
    std::string label, kind, extra, expect;  // expect: the latched fault, "" = none (undetectable or harmless)
    std::string rate_max = "";                 // rig.output_rate_max; "" = the plant's speed bounds (6 rad/s on el)
  };
  const std::vector<Case> cases{
      {"nan", "nan", "channel = \"el\"", "sensor_invalid"},
      {"out_of_range", "out_of_range", "channel = \"el\"\nvalue = 2.0", "envelope"},
      // A jump inside the envelope (to 0.9 rad in one sample: some 60 rad/s over the 20 ms window).
      {"jump", "out_of_range", "channel = \"el\"\nvalue = 0.9", "rate"},
      // A stuck reading is a plausible value. When it comes unstuck the reading jumps by what the
      // beam moved meanwhile (0.12 rad here: 6.06 rad/s over 20 ms, on the edge of the 6 rad/s
      // bound), so this case judges the stuck value alone, without a rate envelope.
      {"stuck", "stuck", "channel = \"el\"", "", "[1e3, 1e3]"},
      {"delayed", "delayed", "channel = \"el\"\ndelay_ms = 30.0", ""},
      {"intermittent", "intermittent", "probability = 0.3", ""},
  };
  constexpr double kStartS = 2.0;
  for (const auto& c : cases) {
    const std::string dir = rotorlab::testing::MakeScratchDir("fault-sensor-" + c.label);
    const std::string rig = "ft-sensor-" + c.label + "-" + std::to_string(getpid());
    std::vector<std::pair<std::string, std::string>> overrides{
        {"rig.name", "\"" + rig + "\""}, {"dds.domain", "73"}, {"rig.output_min", "[-3.5, -1.2]"}, {"rig.output_max", "[3.5, 1.2]"}};
    if (!c.rate_max.empty()) overrides.emplace_back("rig.output_rate_max", c.rate_max);
    const std::string config = rotorlab::config::WriteDeploymentVariant(
        std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-lockstep.toml", dir + "/rig.toml", overrides,
        "[[sim.faults]]\nkind = \"" + c.kind + "\"\nstart_s = " + std::to_string(kStartS) + "\nduration_s = 0.5\n" + c.extra + "\n");
    // Sample k is taken at k periods; the daemon's cycle 1 answers sample 0.
    const auto fault_cycle = static_cast<uint64_t>(std::llround(kStartS * rotorlab::config::LoadDeployment(config).executive.rate_hz)) + 1;
    const auto run = rotorlab::testing::RunLockstep(config, dir, c.label, 4.0);
    const std::string log = ChildProcess::ReadFile(dir + "/" + c.label + "-daemon.err");
    const auto faults = LogLines(log, "safe output until `rotorlab reset`");
    if (c.expect.empty()) {
      EXPECT_TRUE(faults.empty()) << c.label << ": " << log;
      std::printf("[ figure ] %-12s no fault latched (%s)\n", c.label.c_str(),
                  c.kind == "intermittent" ? "lockstep waits for the next sample" : "plausible values, advancing sequence numbers: undetectable by design");
    } else {
      ASSERT_EQ(faults.size(), 1U) << c.label << ": " << log;
      EXPECT_NE(faults[0].find(c.expect + ":"), std::string::npos) << faults[0];
      EXPECT_EQ(CycleOf(faults[0]), fault_cycle) << faults[0];
      std::printf("[ figure ] %-12s %s\n", c.label.c_str(), faults[0].substr(faults[0].find("cycle ")).c_str());
    }
  }
}

TEST(Fault, ASimulatorLogThatBlocksDoesNotStopItsSamples) {
  // The simulator's --log is a FIFO that nobody reads for 6 s: its writes block as on a stalled
  // disk (100 ms in CI once, and the daemon ran 49 cycles without a sample). The sample loop never
  // writes the file itself, so the daemon must not miss a sample meanwhile.
  Rig rig("blocklog", 83);
  const std::string fifo = rig.dir() + "/blocked.csv";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const int reader_fd = open(fifo.c_str(), O_RDONLY | O_NONBLOCK);  // held open, unread: the writer's open succeeds, its writes fill the pipe
  ASSERT_GE(reader_fd, 0);
  rig.StartDaemon();
  rig.StartSim({}, fifo);
  ASSERT_TRUE(WaitUntil([&] { return rig.Safety() == "ok"; }, 30.0)) << rig.DaemonLog();
  (void)rig.Cli({"timing", "reset"});  // the sample ages of these 6 s only
  const std::string before = rig.Status();
  std::this_thread::sleep_for(std::chrono::seconds(6));  // the old stdio log blocked after its 1 MiB buffer, ~2.6 s of rows
  const std::string after = rig.Status();
  const double samples = Number(after, "sensor_samples").value_or(0) - Number(before, "sensor_samples").value_or(0);
  const double cycles = Number(after, "cycle").value_or(0) - Number(before, "cycle").value_or(0);
  // Now read it all, so that the simulator's writer can finish and the simulator exit.
  std::string log_text;
  std::thread reader([&] {
    (void)fcntl(reader_fd, F_SETFL, 0);
    char chunk[65536];
    for (ssize_t n; (n = read(reader_fd, chunk, sizeof chunk)) != 0;) {
      if (n > 0) log_text.append(chunk, static_cast<size_t>(n));
      else if (errno != EINTR) break;
    }
  });
  const auto rc = rig.StopSim(15.0);
  reader.join();
  close(reader_fd);
  const std::string summary = rig.sim().Stdout();
  const std::string age = after.substr(after.find("\"sample_age_us\""));
  std::printf("[ figure ] 6 s with the simulator's log blocked: %.0f cycles, %.0f fresh samples, stale cycles %g -> %g, sample age p99 %.0f us; "
              "then %zu log lines read, log_rows_dropped %g\n",
              cycles, samples, Number(before, "stale_cycles").value_or(-1), Number(after, "stale_cycles").value_or(-1),
              Number(age, "p99").value_or(-1),
              static_cast<size_t>(std::count(log_text.begin(), log_text.end(), '\n')), Number(summary, "log_rows_dropped").value_or(-1));
  EXPECT_EQ(Number(after, "stale_cycles"), Number(before, "stale_cycles")) << "the daemon went without samples while the log was blocked: " << after;
  // Not the share of fresh samples: it depends on the phase between the simulator's and the
  // daemon's clocks (87 % in one CI run, with no stale cycle; FaultLoad.CpuLoadWithStressNg says
  // why). What a stalled simulator shows whatever the phase is old samples.
  const double two_periods_us = 2e6 / rig.deployment().executive.rate_hz;
  EXPECT_LT(Number(age, "p99").value_or(1e9), two_periods_us) << "99 % of cycles used a sample younger than two periods: " << after;
  EXPECT_EQ(rc, 0) << rig.sim().Stderr();
  ASSERT_TRUE(Number(summary, "log_rows_dropped").has_value()) << summary;
  // A row per sample period, lost or not (docs/simulator.md), but for those dropped; and the header.
  const double rows = Number(summary, "samples").value_or(-1) + Number(summary, "lost_samples").value_or(-1) - Number(summary, "log_rows_dropped").value_or(-1);
  EXPECT_EQ(static_cast<double>(std::count(log_text.begin(), log_text.end(), '\n')), rows + 1) << "every row queued while blocked was written once it could be: " << summary;
}

TEST(Fault, AFrozenMonitorDoesNotSlowTheRig) {
  Rig rig("frozen", 74);
  rig.Start();
  ChildProcess events({kBin + "/rotorlab", "events", "-c", rig.config(), "--json"}, rig.dir() + "/ev.out", rig.dir() + "/ev.err");
  ChildProcess monitor({kBin + "/rotorlab", "monitor", "-c", rig.config(), "--json", "--timeout", "60"}, rig.dir() + "/mon.out", rig.dir() + "/mon.err");
  ASSERT_TRUE(WaitUntil([&] { return monitor.Stdout().find("\"cycle\"") != std::string::npos; }, 10.0));
  const double dropped0 = Number(rig.Status(), "telemetry_dropped").value_or(-1);
  events.Signal(SIGSTOP);
  monitor.Signal(SIGSTOP);
  // While they are frozen: commands answered, events produced, State flowing to another monitor.
  for (int i = 0; i < 10; ++i) {
    const auto [rc, out] = rig.Cli({"set", "reference", i % 2 == 0 ? "0.25,0.3" : "0.2,0.3"});
    EXPECT_EQ(rc, 0) << out;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto [rc, samples] = rig.Cli({"monitor", "--count", "200"});
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rc, 0);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const std::string st = rig.Status();
  std::printf("[ figure ] two readers frozen for %.1f s: 10 commands answered, 200 State samples to another monitor in %.2f s, telemetry dropped %g -> %g\n",
              took + 2.0, took, dropped0, Number(st, "telemetry_dropped").value_or(-1));
  EXPECT_EQ(Number(st, "telemetry_dropped").value_or(-1), dropped0);
  EXPECT_EQ(Text(st, "safety"), "ok");
  events.Signal(SIGCONT);
  monitor.Signal(SIGCONT);
  events.Signal(SIGTERM);
  monitor.Signal(SIGTERM);
  EXPECT_TRUE(rig.daemon().running());
}

TEST(Fault, ACommanderThatCrashesMidCommand) {
  Rig rig("commander", 75);
  rig.Start();
  ChildProcess shadow({kBin + "/rotorlab", "shadow", "pid_b", "--cycles", "3000", "-c", rig.config()}, rig.dir() + "/sh.out", rig.dir() + "/sh.err");
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  shadow.Signal(SIGKILL);
  (void)shadow.WaitFor(5.0);
  const auto t0 = std::chrono::steady_clock::now();
  const auto [rc, swap] = rig.Cli({"swap", "pid_b", "--timeout", "10"});
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rc, 0) << swap;
  std::printf("[ figure ] the next commander's swap answered %.2f s later (after the orphaned 3 s shadow): %s\n", took, Text(swap, "message").c_str());
  EXPECT_TRUE(WaitUntil([&] { return Text(rig.Status(), "controller") == "pid_b"; }, 5.0)) << rig.Status();
  EXPECT_TRUE(rig.daemon().running());
}

// The bad-command table of protocol/tests/command_test.cpp, sent to a running daemon:
// through the CLI, and raw over DDS for what the CLI never sends (expired, replayed).
TEST(Fault, BadCommandsAreRefusedAndChangeNothing) {
  Rig rig("badcmd", 80, "", {{"rig.output_min", "[-3.5, -1.2]"}, {"rig.output_max", "[3.5, 1.2]"}});
  rig.Start();
  const std::string before = rig.Status();
  for (const std::vector<std::string>& bad : std::vector<std::vector<std::string>>{{"set", "reference", "0.2,5"},
                                                                                   {"set", "reference", "nan,0.3"},
                                                                                   {"set", "reference", "0.2"},
                                                                                   {"swap", "../../tmp/evil"},
                                                                                   {"swap", "nope"},
                                                                                   {"shadow", "pid_b", "--cycles", "0"},
                                                                                   {"params", "pid", "--set", "kp=nan"},
                                                                                   {"params", "../pid"}}) {
    const auto [rc, out] = rig.Cli(bad);
    EXPECT_NE(rc, 0) << bad[0] << " " << bad[1] << " was accepted: " << out;
  }
  rotorlab::ipc::DdsParticipant dds(80, true);
  rotorlab::ipc::DdsWriter writer(dds, &rotorlab_msg_Command_desc, rotorlab::protocol::kOperatorCommandTopic, rotorlab::ipc::TopicQos::kCommand);
  rotorlab::ipc::DdsReader reader(dds, &rotorlab_msg_CommandReply_desc, rotorlab::ipc::kCommandReplyTopic, rotorlab::ipc::TopicQos::kCommand);
  ASSERT_TRUE(WaitUntil([&] { return writer.MatchedReaders() > 0; }, 10.0));
  auto send = [&](uint64_t id, double az, int64_t issued) {
    double values[2] = {az, 0.3};
    rotorlab_msg_Command cmd = RawCommand(rig.name(), "replayer", id, "reference", "", values, 2, issued);
    EXPECT_TRUE(writer.Write(&cmd));
    std::string message;
    int result = -1;
    WaitUntil([&] {
      reader.TakeEach<rotorlab_msg_CommandReply>([&](const rotorlab_msg_CommandReply& r) {
        if (r.id == id) {
          message = r.message;
          result = r.result;
        }
      });
      return result >= 0;
    }, 10.0);
    return std::make_pair(result, message);
  };
  const int64_t now = rotorlab::RealtimeNowNs();
  const auto expired = send(1, 0.35, now - 60'000'000'000LL);
  EXPECT_EQ(expired.first, 3) << expired.second;
  EXPECT_NE(expired.second.find("expired"), std::string::npos) << expired.second;
  const auto first = send(2, 0.25, rotorlab::RealtimeNowNs());
  EXPECT_EQ(first.first, 0) << first.second;
  const auto replay = send(2, 0.35, rotorlab::RealtimeNowNs());  // the same client and id, other values
  EXPECT_EQ(replay.first, 3) << replay.second;
  EXPECT_NE(replay.second.find("replayed"), std::string::npos) << replay.second;
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const std::string after = rig.Status();
  for (const char* key : {"controller", "safety"}) EXPECT_EQ(Text(after, key), Text(before, key)) << key;
  for (const char* key : {"param_version", "swaps", "rollbacks"}) EXPECT_EQ(Number(after, key), Number(before, key)) << key;
  const auto [rc, state] = rig.Cli({"monitor", "--count", "1"});
  EXPECT_NE(state.find("\"r\":[0.25,0.29999999999999999]"), std::string::npos) << "only the one valid, fresh command took effect: " << state;
  const auto refusals = LogLines(rig.DaemonLog(), "refused");
  std::printf("[ figure ] %zu bad commands refused with a reason, state unchanged; e.g. %s\n", refusals.size(),
              refusals.empty() ? "" : refusals.back().substr(refusals.back().find("cycle")).c_str());
  EXPECT_GE(refusals.size(), 8U);
}

// Discovery has two independent halves: a client can see the daemon's reply writer before that
// writer has seen the client's reader, and a volatile reply written then never reaches it. Here the
// client's reader does not even exist when the command is answered: it appears a second later,
// tagged with the client's name, and still gets the reply (the daemon writes it again on the match).
TEST(Fault, AReplyReachesAClientWhoseReaderIsDiscoveredLate) {
  Rig rig("latereply", 81);
  rig.Start();
  rotorlab::ipc::DdsParticipant dds(81, true);
  rotorlab::ipc::DdsWriter writer(dds, &rotorlab_msg_Command_desc, rotorlab::protocol::kOperatorCommandTopic, rotorlab::ipc::TopicQos::kCommand);
  ASSERT_TRUE(WaitUntil([&] { return writer.MatchedReaders() > 0; }, 10.0));
  const std::string client = "latehost:1:test";
  double values[2] = {0.25, 0.3};
  rotorlab_msg_Command cmd = RawCommand(rig.name(), client.c_str(), 7, "reference", "", values, 2, rotorlab::RealtimeNowNs());
  ASSERT_TRUE(writer.Write(&cmd));
  // The daemon has answered (its log says so) before this client has any reply reader.
  ASSERT_TRUE(WaitUntil([&] { return !LogLines(rig.DaemonLog(), "reference from " + client).empty(); }, 10.0)) << rig.DaemonLog();
  std::this_thread::sleep_for(std::chrono::seconds(1));
  rotorlab::ipc::DdsReader reader(dds, &rotorlab_msg_CommandReply_desc, rotorlab::ipc::kCommandReplyTopic, rotorlab::ipc::TopicQos::kCommand, 256,
                                  rotorlab::ipc::QosExtras::UserData(rotorlab::protocol::ClientEndpointTag(client)));
  int result = -1;
  uint64_t cycle = 0;
  WaitUntil([&] {
    reader.TakeEach<rotorlab_msg_CommandReply>([&](const rotorlab_msg_CommandReply& r) {
      if (r.id == 7 && std::string(r.client) == client) {
        result = r.result;
        cycle = r.effective_cycle;
      }
    });
    return result >= 0;
  }, 5.0);
  EXPECT_EQ(result, 0) << "no reply reached the late reader";
  EXPECT_GT(cycle, 0U);
}

// A DDS writer of this process, as fast as it can, without waiting for replies.
TEST(Fault, ACommandFloodLeavesTheRtLoopAlone) {
  Rig rig("flood", 76);
  rig.Start();
  const std::string before = rig.Status();
  constexpr int kCommands = 5000;
  uint64_t replies = 0, ok = 0;
  double seconds = 0;
  {
    rotorlab::ipc::DdsParticipant dds(76, true);
    rotorlab::ipc::DdsWriter writer(dds, &rotorlab_msg_Command_desc, rotorlab::protocol::kOperatorCommandTopic, rotorlab::ipc::TopicQos::kCommand);
    rotorlab::ipc::DdsReader reader(dds, &rotorlab_msg_CommandReply_desc, rotorlab::ipc::kCommandReplyTopic, rotorlab::ipc::TopicQos::kCommand, 1 << 14);
    ASSERT_TRUE(WaitUntil([&] { return writer.MatchedReaders() > 0; }, 10.0));
    double values[2] = {0.2, 0.3};
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < kCommands; ++i) {
      rotorlab_msg_Command cmd = RawCommand(rig.name(), "flood", static_cast<uint64_t>(i) + 1, "reference", "", values, 2);
      (void)writer.Write(&cmd);
    }
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Until every command is answered, or 2 s pass without a new reply.
    auto last_reply = std::chrono::steady_clock::now();
    WaitUntil([&] {
      const uint64_t n = replies;
      reader.TakeEach<rotorlab_msg_CommandReply>([&](const rotorlab_msg_CommandReply& r) {
        ++replies;
        ok += r.result == 0;
      });
      if (replies != n) last_reply = std::chrono::steady_clock::now();
      return replies >= static_cast<uint64_t>(kCommands) || std::chrono::steady_clock::now() - last_reply > std::chrono::seconds(2);
    }, 60.0, 0.1);
  }
  const auto [rc, after_cmd] = rig.Cli({"set", "reference", "0.2,0.3"});
  const std::string after = rig.Status();
  std::printf("[ figure ] %d commands written in %.2f s (%.0f/s): %llu answered (%llu applied), the rest dropped by the reader's keep-last 32; "
              "stale cycles %g -> %g, overruns %g -> %g\n",
              kCommands, seconds, kCommands / seconds, static_cast<unsigned long long>(replies), static_cast<unsigned long long>(ok),
              Number(before, "stale_cycles").value_or(-1), Number(after, "stale_cycles").value_or(-1), Number(before, "overruns").value_or(-1),
              Number(after, "overruns").value_or(-1));
  EXPECT_EQ(rc, 0) << "a command after the flood is answered: " << after_cmd;
  EXPECT_GT(replies, 0U);
  EXPECT_EQ(Number(after, "stale_cycles"), Number(before, "stale_cycles")) << "the RT loop never went without its sensor";
  EXPECT_EQ(Text(after, "safety"), "ok");
  EXPECT_TRUE(rig.daemon().running());
}

// stress-ng on both CPUs at normal priority while the rig runs at 1 kHz, SCHED_FIFO.
TEST(FaultLoad, CpuLoadWithStressNg) {
  Rig rig("stress", 77);
  rig.Start();
  (void)rig.Cli({"timing", "reset"});
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const std::string before = rig.Status();
  ChildProcess stress({"stress-ng", "--cpu", "2", "--timeout", "8s", "--quiet"}, rig.dir() + "/stress.out", rig.dir() + "/stress.err");
  ASSERT_EQ(stress.WaitFor(30.0), 0) << stress.Stderr();
  const std::string after = rig.Status();
  const double cycles = Number(after, "cycle").value_or(0) - Number(before, "cycle").value_or(0);
  const double samples = Number(after, "sensor_samples").value_or(0) - Number(before, "sensor_samples").value_or(0);
  const std::string wake = after.substr(after.find("\"wake_latency_us\""));
  const std::string age = after.substr(after.find("\"sample_age_us\""));
  std::printf("[ figure ] 8 s of stress-ng --cpu 2: %.0f cycles, %.0f fresh samples (%.2f %%), overruns %g, missed %g, stale cycles %g, "
              "wake latency p99 %.0f us, max %.0f us, sample age p99 %.0f us, max %.0f us\n",
              cycles, samples, 100.0 * samples / std::max(1.0, cycles), Number(after, "overruns").value_or(-1), Number(after, "missed").value_or(-1),
              Number(after, "stale_cycles").value_or(-1), Number(wake, "p99").value_or(-1), Number(wake, "max").value_or(-1),
              Number(age, "p99").value_or(-1), Number(age, "max").value_or(-1));
  EXPECT_EQ(Text(after, "safety"), "ok") << after;
  EXPECT_EQ(Text(after, "latched_fault"), "") << after;
  EXPECT_EQ(Number(after, "stale_cycles"), Number(before, "stale_cycles")) << "the RT loop never went without its sensor";
  // The simulator and the daemon tick at 1 kHz on their own clocks, at a phase set by when each
  // started: when the simulator's sample lands just before the daemon's wake-up, jitter moves it
  // across and one period gets two samples, the next none (it keeps the last). So the share of
  // cycles with a fresh sample depends on that phase (97.6 % to 100 % in CI under this load) and is
  // only printed. What starvation of the simulator would show, whatever the phase, is old samples:
  // 99 % of cycles used one younger than two periods.
  EXPECT_LT(Number(age, "p99").value_or(1e9), 2000.0) << "the RT loop kept its sensor: " << after;
  EXPECT_TRUE(rig.daemon().running());
}

TEST(FaultLoad, TenThousandSwapsUnderLoad) {
  // A swap every cycle or two re-seeds each PID bumplessly every time: the loop is left with about
  // its integral action, and the beam wanders (the azimuth reached the default envelope's -2.25 rad
  // in 12 s). What is tested here is the swap machinery, so the envelope lies beyond the stops.
  Rig rig("swaps", 78, "", kEnvelopeBeyondStops);
  rig.Start();
  const int swaps = std::getenv("ROTORLAB_FAULT_SWAPS") != nullptr ? std::atoi(std::getenv("ROTORLAB_FAULT_SWAPS")) : 10000;
  ChildProcess stress({"stress-ng", "--cpu", "2", "--timeout", "600s", "--quiet"}, rig.dir() + "/stress.out", rig.dir() + "/stress.err");
  const std::string before = rig.Status();
  int ok = 0;
  double max_s = 0;
  const auto t0 = std::chrono::steady_clock::now();
  {
    rotorlab::ipc::DdsParticipant dds(78, true);
    rotorlab::ipc::DdsWriter writer(dds, &rotorlab_msg_Command_desc, rotorlab::protocol::kSupervisorCommandTopic, rotorlab::ipc::TopicQos::kCommand);
    rotorlab::ipc::DdsReader reader(dds, &rotorlab_msg_CommandReply_desc, rotorlab::ipc::kCommandReplyTopic, rotorlab::ipc::TopicQos::kCommand);
    ASSERT_TRUE(WaitUntil([&] { return writer.MatchedReaders() > 0; }, 10.0));
    for (int i = 0; i < swaps; ++i) {
      rotorlab_msg_Command cmd = RawCommand(rig.name(), "swapper", static_cast<uint64_t>(i) + 1, "swap", i % 2 == 0 ? "pid_b" : "pid");
      const auto s0 = std::chrono::steady_clock::now();
      ASSERT_TRUE(writer.Write(&cmd));
      bool answered = false;
      while (!answered && std::chrono::steady_clock::now() - s0 < std::chrono::seconds(10)) {
        reader.WaitForData(0.5);
        reader.TakeEach<rotorlab_msg_CommandReply>([&](const rotorlab_msg_CommandReply& r) {
          if (r.id != cmd.id) return;
          answered = true;
          ok += r.result == 0;
        });
      }
      ASSERT_TRUE(answered) << "swap " << i << " unanswered";
      max_s = std::max(max_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count());
    }
  }
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  stress.Signal(SIGTERM);
  (void)stress.WaitFor(10.0);
  std::string after;
  WaitUntil([&] { return Number(after = rig.Status(), "swaps").value_or(0) - Number(before, "swaps").value_or(0) >= swaps; }, 5.0);
  std::printf("[ figure ] %d swaps under stress-ng --cpu 2 in %.1f s (%.0f/s, slowest reply %.1f ms): %d applied, rollbacks %g, stale cycles %g -> %g, "
              "safety %s\n",
              swaps, total_s, swaps / total_s, 1e3 * max_s, ok, Number(after, "rollbacks").value_or(-1), Number(before, "stale_cycles").value_or(-1),
              Number(after, "stale_cycles").value_or(-1), Text(after, "safety").c_str());
  // A swap inside the previous one's rollback window is always inside a window here, so a VM
  // stall during one update rolls that swap back (time_budget, by design); the next swap, to
  // the controller now active again, is then refused as already active. Anything else is a bug.
  const double rollbacks = Number(after, "rollbacks").value_or(-1);
  EXPECT_EQ(ok + rollbacks, swaps) << "every swap applied, but for the one after each rollback";
  EXPECT_EQ(Number(after, "swaps").value_or(0) - Number(before, "swaps").value_or(0), static_cast<double>(ok));
  if (rollbacks > 0) {
    EXPECT_EQ(Text(after, "fault"), "time_budget") << after;
  }
  EXPECT_LE(rollbacks, 0.001 * swaps);
  EXPECT_EQ(Text(after, "safety"), "ok") << after;
  // No cycle ran on the safe output for lack of a sample during the storm.
  EXPECT_EQ(Number(after, "stale_cycles").value_or(-1), Number(before, "stale_cycles").value_or(-2)) << after;
  // Every swap retires a controller through the RT event queue: none of those events was lost.
  EXPECT_EQ(Number(after, "events_dropped").value_or(-1), 0) << after;
  EXPECT_TRUE(rig.daemon().running());
}

size_t IceoryxShmEntries() {
  size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm")) n += e.path().filename().string().find("iceoryx") != std::string::npos;
  return n;
}

TEST(RoudiFault, KillingRoudiLeavesTheRigRunningAndAPowerLossLeavesNothingThatBlocksAStart) {
  if (std::system("pgrep -x iox-roudi > /dev/null") == 0) GTEST_SKIP() << "an iox-roudi that this test did not start is running; it will not be killed";
  const std::string dir = rotorlab::testing::MakeScratchDir("fault-roudi");
  auto roudi = std::make_unique<ChildProcess>(std::vector<std::string>{"iox-roudi", "-l", "warning"}, dir + "/roudi1.out", dir + "/roudi1.err");
  ASSERT_TRUE(WaitUntil([] { return std::filesystem::exists("/dev/shm/iceoryx_mgmt"); }, 10.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  Rig rig("roudi", 79);
  rig.Start();
  const double samples0 = Number(rig.Status(), "sensor_samples").value_or(0);
  roudi->Signal(SIGKILL);
  (void)roudi->WaitFor(5.0);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const std::string st = rig.Status();
  const double samples = Number(st, "sensor_samples").value_or(0) - samples0;
  std::printf("[ figure ] kill -9 of iox-roudi: 2 s later the daemon and simulator run on, %.0f fresh samples since, safety %s\n", samples,
              Text(st, "safety").c_str());
  EXPECT_TRUE(rig.daemon().running());
  EXPECT_TRUE(rig.sim().running());
  EXPECT_EQ(Text(st, "safety"), "ok") << st;
  EXPECT_GT(samples, 1500.0) << "the shared memory they hold keeps working without RouDi";

  // A power loss: everything gone at once, the shared memory files left behind.
  rig.daemon().Signal(SIGKILL);
  rig.sim().Signal(SIGKILL);
  (void)rig.daemon().WaitFor(5.0);
  (void)rig.sim().WaitFor(5.0);
  const size_t leftover = IceoryxShmEntries();
  EXPECT_GT(leftover, 0U) << "nothing left behind: the test would prove nothing";
  const auto t0 = std::chrono::steady_clock::now();
  roudi = std::make_unique<ChildProcess>(std::vector<std::string>{"iox-roudi", "-l", "warning"}, dir + "/roudi2.out", dir + "/roudi2.err");
  ASSERT_TRUE(WaitUntil([] { return std::filesystem::exists("/dev/shm/iceoryx_mgmt"); }, 10.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  rig.StartDaemon();
  rig.StartSim();
  ASSERT_TRUE(WaitUntil([&] { return rig.Safety() == "ok"; }, 30.0)) << rig.DaemonLog() << roudi->Stderr();
  std::printf("[ figure ] power loss with %zu iceoryx files left in /dev/shm: a clean start (RouDi, daemon, simulator) controls the rig again after %.1f s\n",
              leftover, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  rig.daemon().Signal(SIGTERM);
  EXPECT_EQ(rig.daemon().WaitFor(5.0), 0);
  rig.sim().Signal(SIGTERM);
  (void)rig.sim().WaitFor(5.0);
  roudi->Signal(SIGTERM);
  (void)roudi->WaitFor(10.0);
}

}  // namespace
}  // namespace rotorlab::fault
