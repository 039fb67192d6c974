// The sensor timing mode on real processes: rotorlabd runs a cycle per arriving sample of a
// realtime rotorlab-sim at 500 Hz; when the simulator is stopped (SIGSTOP) the waits time out, each
// counted as a missed sample, and the rig goes to its safe output; beyond safety.stale_fault_ms the
// fault latches, and only `rotorlab reset` brings the controller back. Also:
// `rotorlab timing reset` takes effect at a cycle boundary that Status then reports, and Status
// carries the timing histograms in the documented JSON shape.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <csignal>
#include <cctype>
#include <thread>

#include "child_process.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/ipc/dds.hpp"
#include "rotorlab/protocol/verbs.hpp"
#include "rotorlab/config/variant.hpp"

using rotorlab::testing::ChildProcess;

namespace {
constexpr int kDomain = 47;
const std::string kBin = ROTORLAB_BIN_DIR;

// The unsigned integer after "key": in a flat JSON text (no std::regex: GCC 12 warns falsely inside
// it under the sanitizers, and -Werror is on).
uint64_t Field(const std::string& json, const std::string& key) {
  const std::string needle = "\"" + key + "\":";
  const auto at = json.find(needle);
  if (at == std::string::npos || at + needle.size() >= json.size() || !std::isdigit(static_cast<unsigned char>(json[at + needle.size()]))) {
    return UINT64_MAX;
  }
  return std::stoull(json.substr(at + needle.size()));
}

std::string Status(const std::string& config, const std::string& scratch) {
  const auto [rc, out] = rotorlab::testing::RunCapture({kBin + "/rotorlab", "status", "-c", config, "--json"}, scratch, 20.0);
  EXPECT_EQ(rc, 0);
  return out;
}
}  // namespace

TEST(TimingModes, SensorModeCountsMissedSamplesAndResetsTiming) {
  const std::string dir = rotorlab::testing::MakeScratchDir("timing-modes");
  const std::string rig = "it-sensor-" + std::to_string(getpid());
  const std::string config = rotorlab::config::WriteDeploymentVariant(
      std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-sim.toml", dir + "/rig.toml",
      {{"rig.name", "\"" + rig + "\""},
       {"dds.domain", std::to_string(kDomain)},
       {"executive.timing", "\"sensor\""},
       {"executive.rate_hz", "500.0"},
       {"sim.rate_hz", "500.0"},
       {"sim.step_s", "0.002"},
       {"telemetry.status_period_ms", "100.0"}});
  ChildProcess sim({kBin + "/rotorlab-sim", "--config", config}, dir + "/sim.out", dir + "/sim.err");
  ChildProcess daemon({kBin + "/rotorlabd", "--config", config}, dir + "/daemon.out", dir + "/daemon.err");
  std::this_thread::sleep_for(std::chrono::seconds(3));

  // One cycle per sample: cycles and fresh samples advance together, no timeouts.
  const std::string before = Status(config, dir + "/s1");
  ASSERT_NE(Field(before, "cycle"), UINT64_MAX) << before << daemon.Stderr();
  EXPECT_GT(Field(before, "cycle"), 1000u);  // ≈ 1500 after 3 s at 500 Hz
  // Signed: a sample counted before its cycle makes sensor_samples the larger by one.
  const auto lag = static_cast<int64_t>(Field(before, "cycle")) - static_cast<int64_t>(Field(before, "sensor_samples"));
  EXPECT_LE(std::llabs(lag), 5) << before;
  EXPECT_EQ(Field(before, "missed"), 0u) << before;
  EXPECT_NE(before.find("\"safety\":\"ok\""), std::string::npos) << before;
  // The documented shape: "timing":{"wake_latency_us":{"p50":…,"p99":…,"p999":…,"max":…},"sample_age_us":{…
  size_t at = before.find("\"timing\":{\"wake_latency_us\":{\"p50\":");
  ASSERT_NE(at, std::string::npos) << before;
  for (const char* key : {"\"p99\":", "\"p999\":", "\"max\":", "},\"sample_age_us\":{\"p50\":"}) {
    at = before.find(key, at);
    ASSERT_NE(at, std::string::npos) << key << " in " << before;
  }

  // The simulator freezes for 0.5 s: each 50 ms wait without a sample is a missed one.
  sim.Signal(SIGSTOP);
  const auto frozen_at = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const std::string frozen = Status(config, dir + "/s2");
  const double frozen_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - frozen_at).count();
  sim.Signal(SIGCONT);
  // One miss per 50 ms timeout while frozen (≥ 0.5 s, plus however long the status query took).
  EXPECT_GE(Field(frozen, "missed"), 6u) << frozen;
  EXPECT_LE(static_cast<double>(Field(frozen, "missed")), frozen_s / 0.05 + 2) << frozen;
  // Frozen beyond safety.stale_fault_ms (250 ms): a latched sensor_stale fault (issue 10).
  EXPECT_NE(frozen.find("\"safety\":\"fault\""), std::string::npos) << frozen;
  EXPECT_NE(frozen.find("\"latched_fault\":\"sensor_stale\""), std::string::npos) << frozen;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const std::string still = Status(config, dir + "/s3a");
  EXPECT_NE(still.find("\"safety\":\"fault\""), std::string::npos) << "fresh samples again, but latched until a reset: " << still;
  const auto [rc_reset, reset_reply] = rotorlab::testing::RunCapture({kBin + "/rotorlab", "reset", "-c", config, "--json"}, dir + "/rs", 20.0);
  EXPECT_EQ(rc_reset, 0) << reset_reply;
  EXPECT_NE(reset_reply.find("fault sensor_stale cleared"), std::string::npos) << reset_reply;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::string back = Status(config, dir + "/s3");
  EXPECT_NE(back.find("\"safety\":\"ok\""), std::string::npos) << back;
  EXPECT_NE(back.find("\"latched_fault\":\"\""), std::string::npos) << back;

  // timing reset: applied at a cycle boundary; Status reports that cycle and fresh counts.
  const auto [rc, reply] = rotorlab::testing::RunCapture({kBin + "/rotorlab", "timing", "reset", "-c", config, "--json"}, dir + "/reset", 20.0);
  EXPECT_EQ(rc, 0) << reply;
  const uint64_t effective = Field(reply, "effective_cycle");
  EXPECT_NE(reply.find("\"result\":0"), std::string::npos) << reply;
  EXPECT_GT(effective, Field(back, "cycle"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::string after = Status(config, dir + "/s4");
  EXPECT_EQ(Field(after, "reset_cycle"), effective) << after;
  EXPECT_LT(Field(after, "samples"), 400u) << after;  // counted since the reset only (≈ 150)
  // Status is a snapshot field by field, not atomic: the RT thread may finish one more cycle
  // between the telemetry thread's read of `cycle` and of the histograms (seen in CI: 122 vs 121).
  EXPECT_LE(Field(after, "samples"), Field(after, "cycle") - effective + 2) << after;

  // An unknown verb is answered with a reason, not ignored.
  {
    rotorlab::ipc::DdsParticipant dds(kDomain, true);
    rotorlab::ipc::DdsWriter writer(dds, &rotorlab_msg_Command_desc, rotorlab::protocol::kOperatorCommandTopic, rotorlab::ipc::TopicQos::kCommand);
    rotorlab::ipc::DdsReader replies(dds, &rotorlab_msg_CommandReply_desc, rotorlab::ipc::kCommandReplyTopic, rotorlab::ipc::TopicQos::kCommand);
    for (int i = 0; i < 500 && writer.MatchedReaders() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    rotorlab_msg_Command cmd{};
    cmd.issued_unix_ns = rotorlab::RealtimeNowNs();
    rotorlab::ipc::CopyString(cmd.rig, rig);
    rotorlab::ipc::CopyString(cmd.client, "timing-modes-test");
    cmd.id = 77;
    rotorlab::ipc::CopyString(cmd.verb, "fly");
    ASSERT_TRUE(writer.Write(&cmd));
    std::string message;
    int32_t result = -1;
    for (int i = 0; i < 50 && result < 0; ++i) {
      replies.WaitForData(0.1);
      replies.TakeEach<rotorlab_msg_CommandReply>([&](const rotorlab_msg_CommandReply& r) {
        if (r.id == 77) {
          result = r.result;
          message = r.message;
        }
      });
    }
    EXPECT_EQ(result, 1);  // CommandResult::kUnknownVerb
    EXPECT_NE(message.find("unknown verb \"fly\" (known: swap, shadow, reference, params"), std::string::npos) << message;
  }
  daemon.Signal(SIGTERM);
  EXPECT_EQ(daemon.WaitFor(5.0), 0) << daemon.Stderr();
  sim.Signal(SIGTERM);
  EXPECT_EQ(sim.WaitFor(5.0), 0);
}
