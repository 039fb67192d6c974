// `rotorlab events`: the rig's Event topic (reliable, transient-local, keep-last 64): the recent
// history first, then every new event as it happens (docs/monitoring.md).
#include <chrono>
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "rotorlab/common/json.hpp"
#include "rotorlab/common/signals.hpp"

namespace rotorlab::tools {

std::string EventJson(const rotorlab_msg_Event& e) {
  json::Writer w;
  w.BeginObject()
      .Key("rig").String(e.rig)
      .Key("seq").Unsigned(e.seq)
      .Key("cycle").Unsigned(e.cycle)
      .Key("t").Number(e.t)
      .Key("severity").String(e.severity)
      .Key("kind").String(e.kind)
      .Key("source").String(e.source)
      .Key("message").String(e.message)
      .EndObject();
  return w.str();
}

int RunEvents(const ConnectOptions& connect, const EventsOptions& options) {
  InstallTerminationHandler();
  Connection c = Connect(connect);
  ipc::DdsReader reader(*c.participant, &rotorlab_msg_Event_desc, ipc::kEventTopic, ipc::TopicQos::kEvent);
  RigWatch watch(c);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  uint64_t shown = 0, missing = 0;
  std::map<std::string, uint64_t> last_seq;  // per rig, to count events a reader did not get
  while (!TerminationRequested() && !(options.seconds > 0 && elapsed() >= options.seconds) && !(options.count > 0 && shown >= options.count)) {
    if (!watch.any_seen() && shown == 0 && elapsed() > connect.timeout_s) {
      std::fprintf(stderr, "rotorlab events: %s\n", NoAnswerMessage("Status or Event", c, connect.timeout_s).c_str());
      return 2;
    }
    reader.WaitForData(0.1);
    for (const auto& change : watch.Poll([](const rotorlab_msg_Status&) {})) {
      if (change.kind == RigWatch::Change::kLost) std::fprintf(stderr, "rotorlab events: rig '%s' LOST: %s\n", change.rig.c_str(), change.why.c_str());
      else std::fprintf(stderr, "rotorlab events: rig '%s' is back\n", change.rig.c_str());
    }
    reader.TakeEach<rotorlab_msg_Event>([&](const rotorlab_msg_Event& e) {
      if (!c.rig_filter.empty() && c.rig_filter != e.rig) return;
      if (options.count > 0 && shown >= options.count) return;
      uint64_t& last = last_seq[e.rig];
      // A restarted daemon numbers from 1 again; only a forward jump is a loss (the first sample
      // of a late joiner starts wherever the kept history starts).
      if (last > 0 && e.seq > last + 1) missing += e.seq - last - 1;
      last = e.seq;
      if (options.json) {
        std::printf("%s\n", EventJson(e).c_str());
      } else {
        std::printf("%-12s cycle %-9llu t=%9.3f s  %-7s %-16s %s%s%s\n", e.rig, static_cast<unsigned long long>(e.cycle), e.t, e.severity, e.kind,
                    e.message, std::string(e.source) == "daemon" ? "" : "  [", std::string(e.source) == "daemon" ? "" : (std::string(e.source) + "]").c_str());
      }
      std::fflush(stdout);
      ++shown;
    });
  }
  if (missing > 0) std::fprintf(stderr, "rotorlab events: %llu events not received (gaps in seq)\n", static_cast<unsigned long long>(missing));
  return 0;
}

}  // namespace rotorlab::tools
