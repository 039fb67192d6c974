#pragma once
// The parts of HTTP/1.1 and WebSocket (RFC 6455) that `rotorlab web` serves: a GET request's
// head, the opening handshake, and frames. Pure functions on bytes, so that they are unit-tested
// without sockets. Not realtime-safe (strings); the bridge runs on no RT thread.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace rotorlab::web {

struct HttpRequest {
  std::string method;  ///< "GET"
  std::string target;  ///< "/index.html?x=1" as sent
  std::string path;    ///< the target without its query, percent-decoding not applied
  std::map<std::string, std::string> headers;  ///< names lower-cased, values trimmed
};

/// Parse a request head ("…\r\n\r\n" included). nullopt if it is malformed.
std::optional<HttpRequest> ParseRequestHead(std::string_view head);

/// Sec-WebSocket-Accept for a Sec-WebSocket-Key: base64(SHA-1(key + the RFC's GUID)).
std::string AcceptKey(std::string_view client_key);

/// Is this request a valid WebSocket upgrade (GET, Upgrade: websocket, Connection: upgrade,
/// version 13, a key)? Sets *why when not.
bool IsUpgrade(const HttpRequest& request, std::string* why);

enum class Opcode : uint8_t { kContinuation = 0x0, kText = 0x1, kBinary = 0x2, kClose = 0x8, kPing = 0x9, kPong = 0xA };

/// One server-to-client frame (FIN set, unmasked, as RFC 6455 §5.1 requires of a server).
std::string EncodeFrame(Opcode opcode, std::string_view payload);

struct Frame {
  bool fin = true;
  Opcode opcode = Opcode::kText;
  std::string payload;  ///< unmasked
};

enum class DecodeStatus : uint8_t { kFrame, kIncomplete, kProtocolError };

/// Decode one client-to-server frame from the front of `buffer`. On kFrame, *consumed is its size.
/// Client frames must be masked; control frames must be final and at most 125 bytes; payloads
/// above max_payload are a protocol error (the bridge's commands are small).
DecodeStatus DecodeFrame(std::string_view buffer, size_t max_payload, Frame* frame, size_t* consumed, std::string* why);

/// Content-Type by file extension (text/html, application/javascript, text/css, image/png, …).
std::string_view ContentType(std::string_view path);

/// A request path mapped under a document root: nullopt for anything that could leave it ("..",
/// backslashes, NUL, percent escapes, absolute paths after the leading slash). "/" → "index.html".
std::optional<std::string> SafeRelativePath(std::string_view path);

}  // namespace rotorlab::web
