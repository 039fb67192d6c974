#include "mcap_recording.hpp"

#include <nlohmann/json.hpp>

#include "rotorlab/web/foxglove.hpp"

namespace rotorlab::tools {
namespace {

using nlohmann::json;

std::string Dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

struct KindInfo {
  const char* suffix;
  const char* schema_name;
};
KindInfo Info(RecordedKind k) {
  switch (k) {
    case RecordedKind::kState: return {"state", "rotorlab.State"};
    case RecordedKind::kStatus: return {"status", "rotorlab.Status"};
    case RecordedKind::kEvent: return {"event", "rotorlab.Event"};
    case RecordedKind::kCommand: return {"command", "rotorlab.Command"};
    case RecordedKind::kCommandReply: return {"command_reply", "rotorlab.CommandReply"};
    case RecordedKind::kTrueOutput: return {"true_output", "rotorlab.TrueOutput"};
  }
  return {"unknown", "unknown"};
}

const std::string& SchemaText(RecordedKind k) {
  namespace fox = web::foxglove;
  switch (k) {
    case RecordedKind::kState: return fox::StateSchema();
    case RecordedKind::kStatus: return fox::StatusSchema();
    case RecordedKind::kEvent: return fox::EventSchema();
    case RecordedKind::kCommand: return fox::CommandSchema();
    case RecordedKind::kCommandReply: return fox::CommandReplySchema();
    case RecordedKind::kTrueOutput: return fox::TrueOutputSchema();
  }
  return fox::StateSchema();
}

}  // namespace

McapRecording::McapRecording(const std::string& path, mcap::Compression compression) : writer_(path, mcap::Writer::Options{compression, 1 << 20, "", "rotorlab"}) {}

void McapRecording::SetLabels(const std::string& rig, const std::string& outputs, const std::string& inputs) { labels_[rig] = {outputs, inputs}; }

void McapRecording::Write(const std::string& rig, RecordedKind kind, uint64_t log_time_ns, uint64_t publish_time_ns, const std::string& json_text) {
  auto ch = channels_.find({rig, kind});
  if (ch == channels_.end()) {
    auto schema = schemas_.find(kind);
    if (schema == schemas_.end()) schema = schemas_.emplace(kind, writer_.AddSchema(Info(kind).schema_name, "jsonschema", SchemaText(kind))).first;
    mcap::Metadata meta;
    const auto labels = labels_.find(rig);
    if (kind == RecordedKind::kState && labels != labels_.end()) meta = {{"outputs", labels->second.first}, {"inputs", labels->second.second}};
    ch = channels_.emplace(std::make_pair(rig, kind), writer_.AddChannel(schema->second, "/" + rig + "/" + Info(kind).suffix, "json", meta)).first;
  }
  writer_.Write(ch->second, sequence_[ch->second]++, log_time_ns, publish_time_ns, json_text);
}

std::string CommandJson(const std::string& rig, const std::string& client, uint64_t id, const std::string& verb, const std::string& target,
                        const double* values, uint32_t n_values, double ramp_s, const std::string& text, int64_t issued_unix_ns, const std::string& topic) {
  return Dump({{"rig", rig},
               {"client", client},
               {"id", id},
               {"verb", verb},
               {"target", target},
               {"values", std::vector<double>(values, values + n_values)},
               {"ramp_s", ramp_s},
               {"text", text},
               {"issued_unix_ns", issued_unix_ns},
               {"topic", topic}});
}

std::string CommandReplyJson(const std::string& rig, const std::string& client, uint64_t id, int32_t result, const std::string& message,
                             uint64_t effective_cycle, const std::string& text) {
  return Dump({{"rig", rig}, {"client", client}, {"id", id}, {"result", result}, {"message", message}, {"effective_cycle", effective_cycle}, {"text", text}});
}

}  // namespace rotorlab::tools
