#pragma once
// The Foxglove WebSocket protocol (subprotocol foxglove.websocket.v1), as Foxglove, Lichtblick and
// PlotJuggler speak it: the server's messages as bytes, the client's parsed, and the JSON Schemas
// of the channels `rotorlab web` advertises. Pure functions, unit-tested and fuzzed without
// sockets; the bridge (tools/src/web_bridge.cpp) decides who gets what. docs/monitoring.md.
//
// Server → client: JSON text ops `serverInfo`, `advertise`, `unadvertise`, `status`; binary
// message data = opcode 0x01, uint32 subscription id, uint64 timestamp [ns], payload (little
// endian). Client → server: JSON `subscribe`, `unsubscribe`, `advertise`, `unadvertise`; binary
// message data = opcode 0x01, uint32 client channel id, payload.
//
// Not realtime-safe.

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rotorlab::web::foxglove {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

/// A channel the server offers: JSON messages described by a JSON Schema.
struct Channel {
  uint32_t id = 0;
  std::string topic;        ///< "/<rig>/state"
  std::string schema_name;  ///< "rotorlab.State"
  std::string schema;       ///< JSON Schema text
};

/// The JSON Schemas of rotorlab's State, Status and Event messages as `rotorlab monitor --json`,
/// `rotorlab status --json` and `rotorlab events --json` print them; and of the messages an MCAP
/// recording adds (tools/src/mcap_recording.hpp): a Command, a CommandReply, an experiment's true
/// outputs.
const std::string& StateSchema();
const std::string& StatusSchema();
const std::string& EventSchema();
const std::string& CommandSchema();
const std::string& CommandReplySchema();
const std::string& TrueOutputSchema();

std::string ServerInfo(const std::string& name, bool client_publish, const std::map<std::string, std::string>& metadata, const std::string& session_id);
std::string Advertise(const std::vector<Channel>& channels);
std::string Unadvertise(const std::vector<uint32_t>& channel_ids);
enum class Level : uint8_t { kInfo = 0, kWarning = 1, kError = 2 };
std::string Status(Level level, const std::string& message);
/// A binary message-data frame for a subscription.
std::string MessageData(uint32_t subscription_id, uint64_t timestamp_ns, std::string_view payload);

/// A channel a client advertises to publish on.
struct ClientChannel {
  uint32_t id = 0;
  std::string topic, encoding, schema_name;
};

struct ClientMessage {
  enum class Op : uint8_t { kSubscribe, kUnsubscribe, kAdvertise, kUnadvertise, kMessageData, kUnsupported };
  Op op = Op::kUnsupported;
  std::vector<std::pair<uint32_t, uint32_t>> subscriptions;  ///< subscribe: (subscription id, channel id)
  std::vector<uint32_t> ids;                                 ///< unsubscribe: subscription ids; unadvertise: channel ids
  std::vector<ClientChannel> channels;                       ///< advertise
  uint32_t channel_id = 0;                                   ///< message data: the client's channel
  std::string payload;                                       ///< message data
  std::string name;                                          ///< unsupported: the op as sent
};

/// Parse a client's text (JSON) or binary message. @throws std::invalid_argument saying what is wrong.
ClientMessage ParseText(std::string_view text);
ClientMessage ParseBinary(std::string_view bytes);

}  // namespace rotorlab::web::foxglove
