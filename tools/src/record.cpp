// `rotorlab record` (CSV, or MCAP with Status, Event and the command audit as well), `rotorlab plot`
// (of a CSV or an MCAP recording) and `rotorlab list` (issues 9 and 24, docs/cli.md).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "commands.hpp"
#include "mcap_recording.hpp"
#include "rotorlab/common/number_text.hpp"
#include "rotorlab/common/csv_table.hpp"
#include "rotorlab/common/json.hpp"
#include "rotorlab/common/signals.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/mcap/state_table.hpp"
#include "rotorlab/protocol/verbs.hpp"
#include "rotorlab/plants/deployment_plant.hpp"

namespace rotorlab::tools {
namespace {

/// Column names with units, from the deployment's plant when there is one (y0, u0, … otherwise).
struct Names {
  std::vector<std::string> y, r, u;
  int decimation = 0;  // State every N cycles (0: unknown, inferred from the stream)
};

Names NamesFor(const ConnectOptions& connect) {
  Names n;
  if (connect.config_path.empty()) return n;
  const auto d = config::LoadDeployment(connect.config_path);
  n.decimation = d.telemetry.state_decimation;
  const auto plant = plants::MakeDeploymentPlant(d);
  for (const auto& label : plants::OutputLabels(*plant)) {
    n.y.push_back("y_" + label);
    n.r.push_back("r_" + label);
  }
  for (const auto& label : plants::InputLabels(*plant)) n.u.push_back("u_" + label);
  return n;
}

std::string Column(const std::vector<std::string>& names, const char* prefix, size_t i) {
  return i < names.size() ? names[i] : std::string(prefix) + std::to_string(i);
}

// "y_az[rad]", "y_el[rad]" -> "az[rad],el[rad]": the State channel's labels in an MCAP recording.
std::string Labels(const std::vector<std::string>& columns, size_t n, const char* prefix) {
  std::string out;
  for (size_t i = 0; i < n; ++i) {
    const std::string c = Column(columns, prefix, i);
    out += (i == 0 ? "" : ",") + (c.rfind(std::string(prefix) + "_", 0) == 0 ? c.substr(std::string(prefix).size() + 1) : c);
  }
  return out;
}

// What an MCAP recording keeps beside State: Status, Event, and the command audit (every Command
// on the three role topics and every CommandReply), as the rig's readers see them.
struct AuditReaders {
  explicit AuditReaders(const Connection& c)
      : status(*c.participant, &rotorlab_msg_Status_desc, ipc::kStatusTopic, ipc::TopicQos::kStatus, 256),
        events(*c.participant, &rotorlab_msg_Event_desc, ipc::kEventTopic, ipc::TopicQos::kEvent, 1024),
        replies(*c.participant, &rotorlab_msg_CommandReply_desc, ipc::kCommandReplyTopic, ipc::TopicQos::kCommand, 1024) {
    for (const char* topic : protocol::kCommandTopics) {
      commands.push_back(std::make_unique<ipc::DdsReader>(*c.participant, &rotorlab_msg_Command_desc, topic, ipc::TopicQos::kCommand, 1024));
      command_topics.emplace_back(topic);
    }
  }
  /// Everything that arrived, to the recording.
  void Take(const std::string& rig, McapRecording& out) {
    // Of the rig `rig` ("" any), stamped with the time it arrived.
    auto put = [&](const char* from, RecordedKind kind, const std::string& json) {
      if (!rig.empty() && rig != from) return;
      const auto now = static_cast<uint64_t>(RealtimeNowNs());
      out.Write(from, kind, now, now, json);
    };
    status.TakeEach<rotorlab_msg_Status>([&](const rotorlab_msg_Status& st) { put(st.rig, RecordedKind::kStatus, StatusJson(st)); });
    events.TakeEach<rotorlab_msg_Event>([&](const rotorlab_msg_Event& e) { put(e.rig, RecordedKind::kEvent, EventJson(e)); });
    for (size_t i = 0; i < commands.size(); ++i) {
      commands[i]->TakeEach<rotorlab_msg_Command>([&](const rotorlab_msg_Command& m) {
        put(m.rig, RecordedKind::kCommand,
            CommandJson(m.rig, m.client, m.id, m.verb, m.target, m.values._buffer, m.values._length, m.ramp_s, m.text, m.issued_unix_ns, command_topics[i]));
      });
    }
    replies.TakeEach<rotorlab_msg_CommandReply>([&](const rotorlab_msg_CommandReply& r) {
      put(r.rig, RecordedKind::kCommandReply, CommandReplyJson(r.rig, r.client, r.id, r.result, r.message, r.effective_cycle, r.text));
    });
  }
  ipc::DdsReader status, events, replies;
  std::vector<std::unique_ptr<ipc::DdsReader>> commands;
  std::vector<std::string> command_topics;
};

}  // namespace

int RunRecord(const ConnectOptions& connect, const RecordOptions& options) {
  InstallTerminationHandler();  // Ctrl-C ends the record cleanly, everything received kept
  Names names = NamesFor(connect);
  Connection c = Connect(connect);
  // Best effort, deep: matches the daemon's State writer whether or not it is lossless.
  ipc::DdsReader reader(*c.participant, &rotorlab_msg_State_desc, ipc::kStateTopic, ipc::TopicQos::kState, 1 << 14);
  if (connect.config_path.empty()) {
    // No deployment file: the names, units and decimation from the rig's Status (transient-local,
    // so it arrives at once if the rig runs); without one, y0…, u0… and the inferred decimation.
    ipc::DdsReader status(*c.participant, &rotorlab_msg_Status_desc, ipc::kStatusTopic, ipc::TopicQos::kStatus);
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(std::min(connect.timeout_s, 2.0));
    bool found = false;
    while (!found && std::chrono::steady_clock::now() < until) {
      status.WaitForData(0.1);
      status.TakeEach<rotorlab_msg_Status>([&](const rotorlab_msg_Status& st) {
        if (found || (!c.rig_filter.empty() && c.rig_filter != st.rig)) return;
        for (const auto& label : SplitLabels(st.outputs)) {
          names.y.push_back("y_" + label);
          names.r.push_back("r_" + label);
        }
        for (const auto& label : SplitLabels(st.inputs)) names.u.push_back("u_" + label);
        names.decimation = static_cast<int>(st.state_decimation);
        c.rig_filter = st.rig;  // several rigs on the domain: record the first that answered
        found = true;
      });
    }
  }
  // CSV as samples arrive; or MCAP, closed (summary, footer) when the record ends.
  std::ofstream out;
  std::unique_ptr<McapRecording> mcap;
  std::unique_ptr<AuditReaders> audit;
  if (options.format == RecordFormat::kMcap) {
    try {
      mcap = std::make_unique<McapRecording>(options.out, options.compression);
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "rotorlab record: %s\n", e.what());
      return 1;
    }
    audit = std::make_unique<AuditReaders>(c);
  } else {
    out.open(options.out);
    if (!out) {
      std::fprintf(stderr, "rotorlab record: cannot write %s\n", options.out.c_str());
      return 1;
    }
  }
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  uint64_t kept = 0, lost = 0, last_cycle = 0;
  uint64_t step = names.decimation > 0 ? static_cast<uint64_t>(names.decimation) : 0;
  bool header = false;
  std::string rig;
  while (!TerminationRequested() && !(options.seconds > 0 && elapsed() >= options.seconds) && !(options.count > 0 && kept >= options.count)) {
    if (kept == 0 && elapsed() > connect.timeout_s) {
      std::fprintf(stderr, "rotorlab record: %s\n", NoAnswerMessage("State", c, connect.timeout_s).c_str());
      return 2;
    }
    const bool state_arrived = reader.WaitForData(0.1);
    if (audit) audit->Take(c.rig_filter, *mcap);
    if (!state_arrived) continue;
    reader.TakeEach<rotorlab_msg_State>([&](const rotorlab_msg_State& s) {
      if (!c.rig_filter.empty() && c.rig_filter != s.rig) return;
      if (options.count > 0 && kept >= options.count) return;
      if (!header) {
        rig = s.rig;
        if (mcap) {
          mcap->SetLabels(rig, Labels(names.y, s.y._length, "y"), Labels(names.u, s.u._length, "u"));
        } else {
          out << "t[s],cycle";
          for (uint32_t i = 0; i < s.y._length; ++i) out << ',' << Column(names.y, "y", i);
          for (uint32_t i = 0; i < s.r._length; ++i) out << ',' << Column(names.r, "r", i);
          for (uint32_t i = 0; i < s.u._length; ++i) out << ',' << Column(names.u, "u", i);
          out << ",controller\n";
        }
        header = true;
      } else if (s.cycle > last_cycle) {
        // Gaps in the cycle numbers, at the publication step (the smallest one seen without a config).
        const uint64_t diff = s.cycle - last_cycle;
        if (step == 0 || diff < step) step = diff;
        if (diff > step) lost += diff / step - 1;
      }
      last_cycle = std::max(last_cycle, s.cycle);
      ++kept;
      if (mcap) {
        const auto now = static_cast<uint64_t>(RealtimeNowNs());
        mcap->Write(s.rig, RecordedKind::kState, now, now, ToJson(Decode(s)));
        return;
      }
      out << ExactText(s.t) << ',' << s.cycle;
      for (const auto* seq : {&s.y, &s.r, &s.u}) {
        for (uint32_t i = 0; i < seq->_length; ++i) out << ',' << ExactText(seq->_buffer[i]);
      }
      out << ',' << s.controller << '\n';
    });
  }
  if (mcap) {
    audit->Take(c.rig_filter, *mcap);
    try {
      mcap->Close();
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "rotorlab record: %s\n", e.what());
      return 1;
    }
    std::fprintf(stderr, "rotorlab record: %llu State samples of rig '%s' (%llu messages in all, with Status, Event and the command audit) to %s, %llu lost\n",
                 static_cast<unsigned long long>(kept), rig.c_str(), static_cast<unsigned long long>(mcap->messages()), options.out.c_str(),
                 static_cast<unsigned long long>(lost));
    return lost > 0 ? 5 : 0;
  }
  out.flush();
  std::fprintf(stderr, "rotorlab record: %llu State samples of rig '%s' to %s, %llu lost\n", static_cast<unsigned long long>(kept), rig.c_str(),
               options.out.c_str(), static_cast<unsigned long long>(lost));
  return lost > 0 ? 5 : 0;
}

int RunPlot(const std::string& file, const std::string& out_dir) {
  const std::string dir = out_dir.empty() ? std::filesystem::absolute(file).parent_path().string() : out_dir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  // An MCAP recording is plotted from its State table, kept as DIR/<name>.csv beside the plots.
  std::string csv = file;
  if (mcap::IsMcap(file)) {
    try {
      csv = dir + "/" + std::filesystem::path(file).stem().string() + ".csv";
      std::ofstream(csv) << mcap::StateCsv(mcap::Read(file));
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "rotorlab plot: %s\n", e.what());
      return 1;
    }
  }
  // Controller changes from the file's controller column, if it has one.
  std::vector<std::pair<double, std::string>> changes;
  try {
    const CsvTable table = ReadCsv(csv, {"controller"});
    for (size_t k = 1; k < table.rows.size(); ++k) {
      if (table.text[k][0] != table.text[k - 1][0]) changes.emplace_back(table.rows[k][0], table.text[k][0]);
    }
  } catch (const std::exception&) {
    // No controller column: nothing to mark.
  }
  if (!WritePlots(std::filesystem::absolute(csv).string(), dir, std::filesystem::path(csv).stem().string(), changes)) return 1;
  std::fprintf(stderr, "rotorlab plot: %s/outputs.png, %s/inputs.png\n", dir.c_str(), dir.c_str());
  return 0;
}

int RunList(const ConnectOptions& connect, bool json) {
  Connection c = Connect(connect);
  ipc::DdsReader reader(*c.participant, &rotorlab_msg_Status_desc, ipc::kStatusTopic, ipc::TopicQos::kStatus);
  std::map<std::string, rotorlab_msg_Status> rigs;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(connect.timeout_s);
  while (std::chrono::steady_clock::now() < until && !TerminationRequested()) {
    if (!reader.WaitForData(0.1)) continue;
    reader.TakeEach<rotorlab_msg_Status>([&](const rotorlab_msg_Status& st) { rigs[st.rig] = st; });
  }
  if (rigs.empty()) {
    std::fprintf(stderr, "rotorlab list: no rig answered on DDS domain %d within %.1f s\n", c.domain, connect.timeout_s);
    return 2;
  }
  if (json) {
    json::Writer w;
    w.BeginArray();
    for (const auto& [name, st] : rigs) {
      w.BeginObject().Key("rig").String(name).Key("controller").String(st.controller).Key("safety").String(st.safety).Key("mode").String(st.mode);
      w.Key("cycle").Unsigned(st.cycle).Key("rate_hz").Number(st.rate_hz).EndObject();
    }
    w.EndArray();
    std::printf("%s\n", w.str().c_str());
    return 0;
  }
  std::printf("%-24s %-16s %-20s %-8s %12s %8s\n", "RIG", "CONTROLLER", "SAFETY", "MODE", "CYCLE", "RATE");
  for (const auto& [name, st] : rigs) {
    std::printf("%-24s %-16s %-20s %-8s %12llu %6.0f Hz\n", name.c_str(), st.controller, st.safety, st.mode, static_cast<unsigned long long>(st.cycle), st.rate_hz);
  }
  return 0;
}

}  // namespace rotorlab::tools
