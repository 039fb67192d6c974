#include "rotorlab/web/foxglove.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace rotorlab::web::foxglove {

using nlohmann::json;

namespace {

json Numbers(const char* description) { return {{"type", "array"}, {"items", {{"type", "number"}}}, {"description", description}}; }
json Typed(const char* type, const char* description) { return {{"type", type}, {"description", description}}; }

std::string SchemaText(const char* title, json properties) {
  json schema = {{"$schema", "https://json-schema.org/draft/2020-12/schema"}, {"title", title}, {"type", "object"}, {"properties", std::move(properties)}};
  return schema.dump(-1, ' ', false, json::error_handler_t::replace);
}

void PutU32(std::string& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void PutU64(std::string& out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

uint32_t Id(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number_unsigned() || j[key].get<uint64_t>() > 0xFFFFFFFFULL) {
    throw std::invalid_argument(std::string("\"") + key + "\": an unsigned 32-bit integer is required");
  }
  return j[key].get<uint32_t>();
}
std::string Text(const json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_string()) throw std::invalid_argument(std::string("\"") + key + "\": a string is required");
  return j[key].get<std::string>();
}
const json& Array(const json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_array()) throw std::invalid_argument(std::string("\"") + key + "\": an array is required");
  if (j[key].size() > 4096) throw std::invalid_argument(std::string("\"") + key + "\": more than 4096 entries");
  return j[key];
}
std::vector<uint32_t> Ids(const json& j, const char* key) {
  std::vector<uint32_t> ids;
  for (const json& v : Array(j, key)) {
    if (!v.is_number_unsigned() || v.get<uint64_t>() > 0xFFFFFFFFULL) throw std::invalid_argument(std::string("\"") + key + "\": unsigned 32-bit integers only");
    ids.push_back(v.get<uint32_t>());
  }
  return ids;
}

}  // namespace

const std::string& StateSchema() {
  static const std::string s = SchemaText(
      "rotorlab State", {{"rig", Typed("string", "the rig's name")},
                         {"cycle", Typed("integer", "executive cycle number")},
                         {"t", Typed("number", "time since the executive started [s]")},
                         {"y", Numbers("measured outputs, in the order and units of the Status' outputs (TRMS: azimuth, elevation [rad])")},
                         {"r", Numbers("references, in the units of y")},
                         {"u", Numbers("applied actuator command, in the order and units of the Status' inputs")},
                         {"controller", Typed("string", "the active controller")}});
  return s;
}

const std::string& StatusSchema() {
  const json percentiles = {{"type", "object"},
                            {"properties", {{"p50", {{"type", "number"}}}, {"p99", {{"type", "number"}}}, {"p999", {{"type", "number"}}}, {"max", {{"type", "number"}}}}}};
  const json strings = {{"type", "array"}, {"items", {{"type", "string"}}}};
  static const std::string s = SchemaText(
      "rotorlab Status",
      {{"rig", Typed("string", "the rig's name")},
       {"mode", Typed("string", "running or stopped")},
       {"controller", Typed("string", "the active controller")},
       {"candidate", Typed("string", "the controller in shadow, \"\" if none")},
       {"param_version", Typed("integer", "version of the active controller's parameters")},
       {"swaps", Typed("integer", "swaps committed")},
       {"rollbacks", Typed("integer", "automatic rollbacks")},
       {"safety", Typed("string", "ok, waiting_for_sensor, sensor_stale or fault")},
       {"fault", Typed("string", "the reason of the last rollback")},
       {"cycle", Typed("integer", "executive cycle number")},
       {"uptime_s", Typed("number", "time since the executive started [s]")},
       {"rate_hz", Typed("number", "the executive's rate [Hz]")},
       {"rt", Typed("string", "what the real-time set-up obtained")},
       {"timing",
        {{"type", "object"},
         {"properties",
          {{"wake_latency_us", percentiles}, {"sample_age_us", percentiles}, {"cycle_time_us", percentiles}, {"controller_time_us", percentiles},
           {"overruns", {{"type", "integer"}}}, {"missed", {{"type", "integer"}}}, {"samples", {{"type", "integer"}}}, {"reset_cycle", {{"type", "integer"}}}}}}},
       {"sensor_samples", Typed("integer", "fresh samples used")},
       {"stale_cycles", Typed("integer", "cycles on the safe output for lack of a sample")},
       {"telemetry_dropped", Typed("integer", "telemetry records dropped")},
       {"config_hash", Typed("string", "FNV-1a 64 of the deployment file")},
       {"state_decimation", Typed("integer", "State every this many cycles")},
       {"status_period_s", Typed("number", "Status period [s]")},
       {"outputs", strings},
       {"inputs", strings},
       {"envelope", Typed("string", "the safety envelope")},
       {"events", Typed("integer", "Event samples published")},
       {"events_dropped", Typed("integer", "RT events lost")},
       {"controllers", strings},
       {"latched_fault", Typed("string", "the fault latched now, \"\" if none")},
       {"latched_cycle", Typed("integer", "the cycle it latched at")},
       {"latched_detail", Typed("string", "what was found")},
       {"faults", Typed("integer", "faults latched so far")}});
  return s;
}

const std::string& EventSchema() {
  static const std::string s = SchemaText("rotorlab Event", {{"rig", Typed("string", "the rig's name")},
                                                             {"seq", Typed("integer", "the event's number on its rig")},
                                                             {"cycle", Typed("integer", "the cycle it happened at")},
                                                             {"t", Typed("number", "time since the executive started [s]")},
                                                             {"severity", Typed("string", "info, warning or error")},
                                                             {"kind", Typed("string", "start, swap, fault, refused, ...")},
                                                             {"source", Typed("string", "who caused it")},
                                                             {"message", Typed("string", "what happened")}});
  return s;
}

const std::string& CommandSchema() {
  static const std::string s = SchemaText("rotorlab Command", {{"rig", Typed("string", "the rig addressed")},
                                                               {"client", Typed("string", "who sent it: host:pid:tool")},
                                                               {"id", Typed("integer", "the client's id, echoed in the reply")},
                                                               {"verb", Typed("string", "swap, shadow, reference, params, reset, stop, timing_reset, excite")},
                                                               {"target", Typed("string", "a controller name, or empty")},
                                                               {"values", Numbers("the verb's numbers (a reference: one per output)")},
                                                               {"ramp_s", Typed("number", "a reference's ramp [s]")},
                                                               {"text", Typed("string", "parameters or excitation entries (TOML)")},
                                                               {"issued_unix_ns", Typed("integer", "the sender's CLOCK_REALTIME [ns]")},
                                                               {"topic", Typed("string", "the DDS topic, by role")}});
  return s;
}

const std::string& CommandReplySchema() {
  static const std::string s = SchemaText("rotorlab CommandReply", {{"rig", Typed("string", "the rig that answered")},
                                                                    {"client", Typed("string", "the client answered")},
                                                                    {"id", Typed("integer", "the command's id")},
                                                                    {"result", Typed("integer", "0 applied; the codes of docs/cli.md")},
                                                                    {"message", Typed("string", "what was done or why not")},
                                                                    {"effective_cycle", Typed("integer", "the cycle it took effect at (0: not applied)")},
                                                                    {"text", Typed("string", "a JSON payload (parameters, shadow statistics)")}});
  return s;
}

const std::string& TrueOutputSchema() {
  static const std::string s = SchemaText("rotorlab TrueOutput", {{"cycle", Typed("integer", "executive cycle number")},
                                                                  {"t", Typed("number", "simulated time [s]")},
                                                                  {"y", Numbers("the simulated plant's outputs, without sensor noise")}});
  return s;
}

std::string ServerInfo(const std::string& name, bool client_publish, const std::map<std::string, std::string>& metadata, const std::string& session_id) {
  json capabilities = json::array();
  if (client_publish) capabilities.push_back("clientPublish");
  return json{{"op", "serverInfo"},
              {"name", name},
              {"capabilities", capabilities},
              {"supportedEncodings", json::array({"json"})},
              {"metadata", metadata},
              {"sessionId", session_id}}
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string Advertise(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const Channel& c : channels) {
    list.push_back({{"id", c.id}, {"topic", c.topic}, {"encoding", "json"}, {"schemaName", c.schema_name}, {"schema", c.schema}, {"schemaEncoding", "jsonschema"}});
  }
  return json{{"op", "advertise"}, {"channels", list}}.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string Unadvertise(const std::vector<uint32_t>& channel_ids) { return json{{"op", "unadvertise"}, {"channelIds", channel_ids}}.dump(-1, ' ', false, json::error_handler_t::replace); }

std::string Status(Level level, const std::string& message) {
  return json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string MessageData(uint32_t subscription_id, uint64_t timestamp_ns, std::string_view payload) {
  std::string out;
  out.reserve(13 + payload.size());
  out.push_back(1);
  PutU32(out, subscription_id);
  PutU64(out, timestamp_ns);
  out.append(payload);
  return out;
}

ClientMessage ParseText(std::string_view text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("not JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("op") || !j["op"].is_string()) throw std::invalid_argument("a JSON object with a string \"op\" is required");
  ClientMessage m;
  m.name = j["op"].get<std::string>();
  if (m.name == "subscribe") {
    m.op = ClientMessage::Op::kSubscribe;
    for (const json& s : Array(j, "subscriptions")) m.subscriptions.emplace_back(Id(s, "id"), Id(s, "channelId"));
  } else if (m.name == "unsubscribe") {
    m.op = ClientMessage::Op::kUnsubscribe;
    m.ids = Ids(j, "subscriptionIds");
  } else if (m.name == "advertise") {
    m.op = ClientMessage::Op::kAdvertise;
    for (const json& c : Array(j, "channels")) {
      if (!c.is_object()) throw std::invalid_argument("\"channels\": objects are required");
      m.channels.push_back(ClientChannel{Id(c, "id"), Text(c, "topic"), Text(c, "encoding"), c.contains("schemaName") && c["schemaName"].is_string() ? c["schemaName"].get<std::string>() : ""});
    }
  } else if (m.name == "unadvertise") {
    m.op = ClientMessage::Op::kUnadvertise;
    m.ids = Ids(j, "channelIds");
  }
  return m;
}

ClientMessage ParseBinary(std::string_view bytes) {
  if (bytes.empty()) throw std::invalid_argument("an empty binary message");
  if (static_cast<unsigned char>(bytes[0]) != 1) {
    ClientMessage m;
    m.name = "binary opcode " + std::to_string(static_cast<unsigned char>(bytes[0]));
    return m;
  }
  if (bytes.size() < 5) throw std::invalid_argument("message data shorter than its 5-byte header");
  ClientMessage m;
  m.op = ClientMessage::Op::kMessageData;
  for (int i = 0; i < 4; ++i) m.channel_id |= static_cast<uint32_t>(static_cast<unsigned char>(bytes[1 + i])) << (8 * i);
  m.payload = std::string(bytes.substr(5));
  return m;
}

}  // namespace rotorlab::web::foxglove
