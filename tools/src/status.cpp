// `rotorlab status [--json]`: the rig's Status (reliable, transient-local), printed once.
#include <chrono>
#include <cstdio>

#include "commands.hpp"
#include "rotorlab/common/json.hpp"

namespace rotorlab::tools {

int RunStatus(const ConnectOptions& connect, bool json) {
  Connection c = Connect(connect);
  ipc::DdsReader reader(*c.participant, &rotorlab_msg_Status_desc, ipc::kStatusTopic, ipc::TopicQos::kStatus);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(connect.timeout_s);
  rotorlab_msg_Status found{};
  bool have = false;
  while (!have && std::chrono::steady_clock::now() < deadline) {
    reader.WaitForData(0.1);
    reader.TakeEach<rotorlab_msg_Status>([&](const rotorlab_msg_Status& st) {
      if (!c.rig_filter.empty() && c.rig_filter != st.rig) return;
      found = st;
      have = true;
    });
  }
  if (!have) {
    std::fprintf(stderr, "rotorlab status: %s\n", NoAnswerMessage("Status", c, connect.timeout_s).c_str());
    return 2;
  }
  const auto& s = found;
  if (json) {
    json::Writer w;
    w.BeginObject()
        .Key("rig").String(s.rig)
        .Key("mode").String(s.mode)
        .Key("controller").String(s.controller)
        .Key("safety").String(s.safety)
        .Key("cycle").Unsigned(s.cycle)
        .Key("uptime_s").Number(s.uptime_s)
        .Key("rate_hz").Number(s.rate_hz)
        .Key("rt").String(s.rt)
        .Key("timing").BeginObject()
        .Key("overruns").Unsigned(s.overruns)
        .Key("missed").Unsigned(s.missed)
        .Key("wake_latency_max_us").Number(s.wake_latency_max_us)
        .Key("cycle_time_max_us").Number(s.cycle_time_max_us)
        .EndObject()
        .Key("sensor_samples").Unsigned(s.sensor_samples)
        .Key("stale_cycles").Unsigned(s.stale_cycles)
        .Key("telemetry_dropped").Unsigned(s.telemetry_dropped)
        .Key("config_hash").String(s.config_hash)
        .EndObject();
    std::printf("%s\n", w.str().c_str());
    return 0;
  }
  std::printf("rig          %s\nmode         %s\ncontroller   %s\nsafety       %s\ncycle        %llu (%.1f s up, %.0f Hz)\n", s.rig, s.mode, s.controller,
              s.safety, static_cast<unsigned long long>(s.cycle), s.uptime_s, s.rate_hz);
  std::printf("rt           %s\ntiming       %llu overruns, %llu missed boundaries, wake latency max %.1f us, cycle time max %.1f us\n", s.rt,
              static_cast<unsigned long long>(s.overruns), static_cast<unsigned long long>(s.missed), s.wake_latency_max_us, s.cycle_time_max_us);
  std::printf("sensor       %llu samples, %llu stale cycles\ntelemetry    %llu records dropped\nconfig hash  %s\n",
              static_cast<unsigned long long>(s.sensor_samples), static_cast<unsigned long long>(s.stale_cycles),
              static_cast<unsigned long long>(s.telemetry_dropped), s.config_hash);
  return 0;
}

}  // namespace rotorlab::tools
