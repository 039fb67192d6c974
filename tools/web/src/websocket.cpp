#include "rotorlab/web/websocket.hpp"

#include <openssl/evp.h>
#include <openssl/sha.h>

#include <algorithm>
#include <cctype>

namespace rotorlab::web {
namespace {

std::string Lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Does a comma-separated header value contain this token (case-insensitive)?
bool HasToken(const std::string& value, std::string_view token) {
  size_t start = 0;
  const std::string lower = Lower(value);
  while (start <= lower.size()) {
    size_t comma = lower.find(',', start);
    if (comma == std::string::npos) comma = lower.size();
    if (Trim(std::string_view(lower).substr(start, comma - start)) == token) return true;
    start = comma + 1;
  }
  return false;
}

}  // namespace

std::optional<HttpRequest> ParseRequestHead(std::string_view head) {
  HttpRequest r;
  size_t line_end = head.find("\r\n");
  if (line_end == std::string_view::npos) return std::nullopt;
  const std::string_view request_line = head.substr(0, line_end);
  const size_t sp1 = request_line.find(' ');
  const size_t sp2 = request_line.rfind(' ');
  if (sp1 == std::string_view::npos || sp2 == sp1 || request_line.substr(sp2 + 1).substr(0, 5) != "HTTP/") return std::nullopt;
  r.method = std::string(request_line.substr(0, sp1));
  r.target = std::string(request_line.substr(sp1 + 1, sp2 - sp1 - 1));
  if (r.target.empty() || r.target.front() != '/') return std::nullopt;
  r.path = r.target.substr(0, r.target.find('?'));
  size_t pos = line_end + 2;
  while (pos < head.size()) {
    line_end = head.find("\r\n", pos);
    if (line_end == std::string_view::npos) line_end = head.size();
    const std::string_view line = head.substr(pos, line_end - pos);
    pos = line_end + 2;
    if (line.empty()) break;
    const size_t colon = line.find(':');
    if (colon == std::string_view::npos || colon == 0) return std::nullopt;
    r.headers[Lower(Trim(line.substr(0, colon)))] = std::string(Trim(line.substr(colon + 1)));
  }
  return r;
}

std::string AcceptKey(std::string_view client_key) {
  const std::string input = std::string(client_key) + "258EAFA5-E914-47DA-95CA-C5AB0DC85B11";
  unsigned char digest[SHA_DIGEST_LENGTH];
  SHA1(reinterpret_cast<const unsigned char*>(input.data()), input.size(), digest);
  unsigned char encoded[4 * ((SHA_DIGEST_LENGTH + 2) / 3) + 1];
  const int n = EVP_EncodeBlock(encoded, digest, SHA_DIGEST_LENGTH);
  return std::string(reinterpret_cast<const char*>(encoded), static_cast<size_t>(n));
}

bool IsUpgrade(const HttpRequest& request, std::string* why) {
  auto header = [&](const char* name) {
    const auto it = request.headers.find(name);
    return it == request.headers.end() ? std::string() : it->second;
  };
  if (request.method != "GET") *why = "a WebSocket upgrade must be a GET";
  else if (!HasToken(header("upgrade"), "websocket")) *why = "missing Upgrade: websocket";
  else if (!HasToken(header("connection"), "upgrade")) *why = "missing Connection: Upgrade";
  else if (header("sec-websocket-version") != "13") *why = "only WebSocket version 13 is supported";
  else if (header("sec-websocket-key").empty()) *why = "missing Sec-WebSocket-Key";
  else return true;
  return false;
}

std::string EncodeFrame(Opcode opcode, std::string_view payload) {
  std::string out;
  out.reserve(payload.size() + 10);
  out.push_back(static_cast<char>(0x80 | static_cast<uint8_t>(opcode)));
  const uint64_t n = payload.size();
  if (n < 126) {
    out.push_back(static_cast<char>(n));
  } else if (n <= 0xFFFF) {
    out.push_back(static_cast<char>(126));
    out.push_back(static_cast<char>(n >> 8));
    out.push_back(static_cast<char>(n & 0xFF));
  } else {
    out.push_back(static_cast<char>(127));
    for (int shift = 56; shift >= 0; shift -= 8) out.push_back(static_cast<char>((n >> shift) & 0xFF));
  }
  out.append(payload);
  return out;
}

DecodeStatus DecodeFrame(std::string_view buffer, size_t max_payload, Frame* frame, size_t* consumed, std::string* why) {
  if (buffer.size() < 2) return DecodeStatus::kIncomplete;
  const auto b0 = static_cast<uint8_t>(buffer[0]);
  const auto b1 = static_cast<uint8_t>(buffer[1]);
  if ((b0 & 0x70) != 0) {
    *why = "reserved bits set (no extension was negotiated)";
    return DecodeStatus::kProtocolError;
  }
  const uint8_t op = b0 & 0x0F;
  if (op != 0x0 && op != 0x1 && op != 0x2 && op != 0x8 && op != 0x9 && op != 0xA) {
    *why = "unknown opcode " + std::to_string(op);
    return DecodeStatus::kProtocolError;
  }
  if ((b1 & 0x80) == 0) {
    *why = "client frames must be masked";
    return DecodeStatus::kProtocolError;
  }
  size_t pos = 2;
  uint64_t n = b1 & 0x7F;
  if (n == 126) {
    if (buffer.size() < 4) return DecodeStatus::kIncomplete;
    n = (static_cast<uint64_t>(static_cast<uint8_t>(buffer[2])) << 8) | static_cast<uint8_t>(buffer[3]);
    pos = 4;
  } else if (n == 127) {
    if (buffer.size() < 10) return DecodeStatus::kIncomplete;
    n = 0;
    for (int i = 0; i < 8; ++i) n = (n << 8) | static_cast<uint8_t>(buffer[2 + i]);
    pos = 10;
  }
  const bool control = (op & 0x8) != 0;
  if (control && (n > 125 || (b0 & 0x80) == 0)) {
    *why = "control frames must be final and at most 125 bytes";
    return DecodeStatus::kProtocolError;
  }
  if (n > max_payload) {
    *why = "frame of " + std::to_string(n) + " bytes exceeds the limit of " + std::to_string(max_payload);
    return DecodeStatus::kProtocolError;
  }
  if (buffer.size() < pos + 4 + n) return DecodeStatus::kIncomplete;
  const std::string_view mask = buffer.substr(pos, 4);
  pos += 4;
  frame->fin = (b0 & 0x80) != 0;
  frame->opcode = static_cast<Opcode>(op);
  frame->payload.assign(buffer.substr(pos, n));
  for (size_t i = 0; i < frame->payload.size(); ++i) frame->payload[i] = static_cast<char>(frame->payload[i] ^ mask[i % 4]);
  *consumed = pos + n;
  return DecodeStatus::kFrame;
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

}  // namespace rotorlab::web
