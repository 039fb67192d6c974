#pragma once
// What `rotorlab web` answers to a request head, as pure functions on its fields: a static file, a
// WebSocket session (the station's own protocol at /ws, or a subprotocol the client offers, such
// as foxglove.websocket.v1 on any path), or a refusal with its status and reason. The HTTP parsing
// itself is Boost.Beast's (ParseRequestHead); these decide, and are unit-tested and fuzzed
// without sockets. Not realtime-safe (strings); the bridge runs on no RT thread.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rotorlab::web {

/// The fields of a request head that decide its answer.
struct RequestHead {
  std::string method;  ///< "GET", as sent
  std::string target;  ///< "/index.html?x=1", as sent
  std::string host, origin;
  bool websocket_upgrade = false;          ///< Upgrade: websocket with Connection: upgrade, version 13 and a key
  std::vector<std::string> subprotocols;   ///< Sec-WebSocket-Protocol, in the client's order
  bool keep_alive = false;                 ///< HTTP/1.1 without Connection: close
  bool has_body = false;                   ///< a Content-Length above 0 or chunked
};

/// Parse a request head (the bytes up to and including its blank line, and perhaps more) with
/// Boost.Beast's parser. Returns the head, or nullopt with *status set: 431 when the head exceeds
/// max_head_bytes before its blank line, 400 when it is malformed, 0 when it is incomplete.
std::optional<RequestHead> ParseRequestHead(std::string_view bytes, size_t max_head_bytes, int* status, std::string* why);

struct Route {
  enum class Kind : unsigned char { kFile, kWebSocket, kRefused };
  Kind kind = Kind::kRefused;
  int status = 400;            ///< kRefused: the HTTP status
  std::string reason, why;     ///< kRefused: "Bad Request", and what was wrong
  std::string file;            ///< kFile: the path under the document root
  bool head_only = false;      ///< kFile: HEAD (the headers without the body)
  std::string path, query;     ///< the target split at '?'
  std::string subprotocol;     ///< kWebSocket: the chosen one ("" for the station's protocol at /ws)
};

/// The answer to a head. `subprotocols`: those the server speaks, the first the client offers is
/// chosen. A browser's Origin must name the host it connected to (no cross-site WebSocket).
Route RouteRequest(const RequestHead& head, const std::vector<std::string>& subprotocols);

/// Content-Type by file extension (text/html, application/javascript, text/css, image/png, …).
std::string_view ContentType(std::string_view path);

/// A request path mapped under a document root: nullopt for anything that could leave it ("..",
/// backslashes, NUL, percent escapes, absolute paths after the leading slash). "/" → "index.html".
std::optional<std::string> SafeRelativePath(std::string_view path);

/// "name=value&…" → the value of `name` ("" if absent); no percent-decoding (a token is base64url).
std::string QueryValue(std::string_view query, std::string_view name);

}  // namespace rotorlab::web
