#include "rotorlab/web/routing.hpp"

#include <boost/beast/core/error.hpp>
#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

#include "head_of.hpp"

namespace rotorlab::web {

namespace http = boost::beast::http;

RequestHead HeadOf(const http::request_parser<http::empty_body>& parser) {
  const auto& req = parser.get();
  RequestHead head;
  head.method = std::string(req.method_string());
  head.target = std::string(req.target());
  head.host = std::string(req[http::field::host]);
  head.origin = std::string(req[http::field::origin]);
  head.websocket_upgrade = boost::beast::websocket::is_upgrade(req);
  const auto offered_field = req[http::field::sec_websocket_protocol];
  const std::string_view offered(offered_field.data(), offered_field.size());
  size_t start = 0;
  while (start < offered.size()) {
    size_t comma = offered.find(',', start);
    if (comma == std::string_view::npos) comma = offered.size();
    std::string_view item = offered.substr(start, comma - start);
    while (!item.empty() && (item.front() == ' ' || item.front() == '\t')) item.remove_prefix(1);
    while (!item.empty() && (item.back() == ' ' || item.back() == '\t')) item.remove_suffix(1);
    if (!item.empty()) head.subprotocols.emplace_back(item);
    start = comma + 1;
  }
  head.keep_alive = req.keep_alive();
  head.has_body = parser.chunked() || (parser.content_length() && *parser.content_length() > 0);
  return head;
}

std::optional<RequestHead> ParseRequestHead(std::string_view bytes, size_t max_head_bytes, int* status, std::string* why) {
  http::request_parser<http::empty_body> parser;
  parser.header_limit(static_cast<std::uint32_t>(max_head_bytes));
  parser.eager(false);
  boost::beast::error_code ec;
  size_t used = 0;
  while (!parser.is_header_done() && used < bytes.size()) {
    const size_t n = parser.put(boost::asio::buffer(bytes.data() + used, bytes.size() - used), ec);
    used += n;
    if (ec || n == 0) break;
  }
  if (parser.is_header_done()) return HeadOf(parser);
  *status = ec == http::error::header_limit ? 431 : (!ec || ec == http::error::need_more) ? 0 : 400;
  *why = ec ? ec.message() : "incomplete";
  return std::nullopt;
}

namespace {

Route Refuse(Route r, int status, std::string reason, std::string why) {
  r.kind = Route::Kind::kRefused;
  r.status = status;
  r.reason = std::move(reason);
  r.why = std::move(why);
  return r;
}

// A browser's Origin must name the host it connected to: another site's page cannot drive the rig
// through the operator's browser (cross-site WebSocket hijacking). Tools without Origin pass.
bool SameOrigin(const RequestHead& h) {
  if (h.origin.empty()) return true;
  if (h.host.empty()) return false;
  const size_t scheme = h.origin.find("://");
  return scheme != std::string::npos && h.origin.substr(scheme + 3) == h.host;
}

}  // namespace

Route RouteRequest(const RequestHead& head, const std::vector<std::string>& subprotocols) {
  Route r;
  const size_t q = head.target.find('?');
  r.path = head.target.substr(0, q);
  r.query = q == std::string::npos ? "" : head.target.substr(q + 1);
  if (head.method != "GET" && head.method != "HEAD") return Refuse(r, 405, "Method Not Allowed", head.method + " (only GET)");
  if (head.websocket_upgrade) {
    if (!SameOrigin(head)) return Refuse(r, 403, "Forbidden", "Origin does not match Host");
    for (const std::string& offered : head.subprotocols) {
      for (const std::string& spoken : subprotocols) {
        if (offered == spoken && r.subprotocol.empty()) r.subprotocol = spoken;
      }
    }
    if (r.subprotocol.empty() && r.path != "/ws") {
      std::string known;
      for (const std::string& s : subprotocols) known += (known.empty() ? "" : ", ") + s;
      return Refuse(r, 400, "Bad Request", "a WebSocket on " + r.path + " must offer a subprotocol (" + known + "); the station's own is at /ws");
    }
    r.kind = Route::Kind::kWebSocket;
    return r;
  }
  if (r.path == "/ws") return Refuse(r, 400, "Bad Request", "missing Upgrade: websocket (a WebSocket handshake)");
  const auto rel = SafeRelativePath(r.path);
  if (!rel) return Refuse(r, 400, "Bad Request", "path not allowed");
  r.kind = Route::Kind::kFile;
  r.file = *rel;
  r.head_only = head.method == "HEAD";
  return r;
}

std::string_view ContentType(std::string_view path) {
  auto ends = [&](std::string_view ext) { return path.size() >= ext.size() && path.substr(path.size() - ext.size()) == ext; };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js") || ends(".mjs")) return "application/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".png")) return "image/png";
  if (ends(".svg")) return "image/svg+xml";
  if (ends(".json")) return "application/json";
  if (ends(".ico")) return "image/x-icon";
  return "application/octet-stream";
}

std::optional<std::string> SafeRelativePath(std::string_view path) {
  if (path.empty() || path.front() != '/') return std::nullopt;
  std::string_view rel = path.substr(1);
  if (rel.empty()) return std::string("index.html");
  if (rel.front() == '/') return std::nullopt;
  for (const char c : rel) {
    if (c == '\\' || c == '\0' || c == '%') return std::nullopt;
  }
  size_t start = 0;
  while (start <= rel.size()) {
    size_t slash = rel.find('/', start);
    if (slash == std::string_view::npos) slash = rel.size();
    const std::string_view part = rel.substr(start, slash - start);
    if (part == ".." || part == "." || (part.empty() && slash != rel.size())) return std::nullopt;
    start = slash + 1;
  }
  std::string out(rel);
  if (out.back() == '/') out += "index.html";
  return out;
}

std::string QueryValue(std::string_view query, std::string_view name) {
  size_t start = 0;
  while (start <= query.size()) {
    size_t amp = query.find('&', start);
    if (amp == std::string_view::npos) amp = query.size();
    const std::string_view pair = query.substr(start, amp - start);
    const size_t eq = pair.find('=');
    if (pair.substr(0, eq) == name) return eq == std::string_view::npos ? "" : std::string(pair.substr(eq + 1));
    start = amp + 1;
  }
  return "";
}

}  // namespace rotorlab::web
