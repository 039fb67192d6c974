#include "rotorlab/web/server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "rotorlab/web/websocket.hpp"

namespace rotorlab::web {
namespace {

constexpr size_t kMaxHeadBytes = 16 * 1024;

std::string Response(int code, std::string_view reason, std::string_view type, std::string_view body, std::string_view extra = "") {
  std::ostringstream out;
  out << "HTTP/1.1 " << code << ' ' << reason << "\r\nContent-Type: " << type << "\r\nContent-Length: " << body.size()
      << "\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n"
      << extra << "\r\n"
      << body;
  return out.str();
}

std::string ErrorResponse(int code, std::string_view reason, const std::string& why) {
  return Response(code, reason, "text/plain; charset=utf-8", std::string(reason) + ": " + why + "\n");
}

void SetNonBlocking(int fd) { fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK); }

// A browser's Origin must name the host it connected to: another site's page cannot drive the rig
// through the operator's browser (cross-site WebSocket hijacking). Tools without Origin pass.
bool SameOrigin(const HttpRequest& r) {
  const auto origin = r.headers.find("origin");
  if (origin == r.headers.end()) return true;
  const auto host = r.headers.find("host");
  if (host == r.headers.end()) return false;
  const std::string& o = origin->second;
  const size_t scheme = o.find("://");
  return scheme != std::string::npos && o.substr(scheme + 3) == host->second;
}

}  // namespace

WebServer::WebServer(Options options, Handlers handlers) : options_(std::move(options)), handlers_(std::move(handlers)) {
  listen_fd_ = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  const int one = 1;
  setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(options_.port));
  if (inet_pton(AF_INET, options_.bind.c_str(), &addr.sin_addr) != 1) {
    close(listen_fd_);
    throw std::runtime_error("--bind " + options_.bind + ": not an IPv4 address");
  }
  if (bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || listen(listen_fd_, 16) != 0) {
    const std::string why = std::strerror(errno);
    close(listen_fd_);
    throw std::runtime_error("cannot listen on " + options_.bind + ":" + std::to_string(options_.port) + ": " + why);
  }
  socklen_t len = sizeof addr;
  getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  SetNonBlocking(listen_fd_);
}

WebServer::~WebServer() {
  for (auto& [id, c] : connections_) close(c.fd);
  if (listen_fd_ >= 0) close(listen_fd_);
}

size_t WebServer::sessions() const noexcept {
  size_t n = 0;
  for (const auto& [id, c] : connections_) n += c.websocket && !c.closing ? 1 : 0;
  return n;
}

void WebServer::Poll(int timeout_ms) {
  std::vector<pollfd> fds;
  std::vector<int> ids;
  fds.push_back({listen_fd_, POLLIN, 0});
  ids.push_back(0);
  for (const auto& [id, c] : connections_) {
    fds.push_back({c.fd, static_cast<short>(POLLIN | (c.out.empty() ? 0 : POLLOUT)), 0});
    ids.push_back(id);
  }
  if (poll(fds.data(), fds.size(), timeout_ms) <= 0) return;
  if ((fds[0].revents & POLLIN) != 0) Accept();
  for (size_t i = 1; i < fds.size(); ++i) {
    auto it = connections_.find(ids[i]);
    if (it == connections_.end()) continue;
    if ((fds[i].revents & (POLLERR | POLLNVAL)) != 0) {
      Drop(ids[i], "socket error");
      continue;
    }
    if ((fds[i].revents & (POLLIN | POLLHUP)) != 0) Read(ids[i], it->second);
    it = connections_.find(ids[i]);
    if (it == connections_.end()) continue;
    if (!it->second.out.empty()) Write(it->second);
    if (it->second.closing && it->second.out.empty()) Drop(ids[i], "");
  }
}

void WebServer::Accept() {
  while (true) {
    sockaddr_in peer{};
    socklen_t len = sizeof peer;
    const int fd = accept4(listen_fd_, reinterpret_cast<sockaddr*>(&peer), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    if (connections_.size() >= options_.max_sessions) {
      const std::string busy = ErrorResponse(503, "Service Unavailable", "too many connections");
      (void)!write(fd, busy.data(), busy.size());
      close(fd);
      continue;
    }
    char ip[INET_ADDRSTRLEN] = "?";
    inet_ntop(AF_INET, &peer.sin_addr, ip, sizeof ip);
    Connection c;
    c.fd = fd;
    c.peer = std::string(ip) + ":" + std::to_string(ntohs(peer.sin_port));
    connections_.emplace(next_id_++, std::move(c));
  }
}

void WebServer::Read(int id, Connection& c) {
  char buf[16384];
  while (true) {
    const ssize_t n = read(c.fd, buf, sizeof buf);
    if (n == 0) {
      Drop(id, "the browser closed the connection");
      return;
    }
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      Drop(id, std::string("read: ") + std::strerror(errno));
      return;
    }
    if (!c.closing) c.in.append(buf, static_cast<size_t>(n));
  }
  if (c.closing) return;
  if (c.websocket) {
    ReadFrames(id, c);
    return;
  }
  const size_t head_end = c.in.find("\r\n\r\n");
  if (head_end == std::string::npos) {
    if (c.in.size() > kMaxHeadBytes) {
      Queue(id, c, ErrorResponse(431, "Request Header Fields Too Large", "the request head exceeds 16 KiB"));
      c.closing = true;
    }
    return;
  }
  ServeHttp(id, c, head_end + 4);
}

void WebServer::ServeHttp(int id, Connection& c, size_t head_end) {
  const auto request = ParseRequestHead(std::string_view(c.in).substr(0, head_end));
  c.in.erase(0, head_end);
  c.closing = true;  // one request per connection, unless it becomes a WebSocket
  if (!request) {
    Queue(id, c, ErrorResponse(400, "Bad Request", "malformed request"));
    return;
  }
  if (request->method != "GET" && request->method != "HEAD") {
    Queue(id, c, ErrorResponse(405, "Method Not Allowed", request->method + " (only GET)"));
    return;
  }
  if (request->path == "/ws") {
    std::string why;
    if (!IsUpgrade(*request, &why)) {
      Queue(id, c, ErrorResponse(400, "Bad Request", why));
      return;
    }
    if (!SameOrigin(*request)) {
      Queue(id, c, ErrorResponse(403, "Forbidden", "Origin does not match Host"));
      return;
    }
    Queue(id, c, "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Accept: " +
                     AcceptKey(request->headers.at("sec-websocket-key")) + "\r\n\r\n");
    c.websocket = true;
    c.closing = false;
    if (handlers_.on_open) handlers_.on_open(id, c.peer);
    if (!c.in.empty()) ReadFrames(id, c);
    return;
  }
  const auto rel = SafeRelativePath(request->path);
  if (!rel) {
    Queue(id, c, ErrorResponse(400, "Bad Request", "path not allowed"));
    return;
  }
  std::ifstream file(options_.root + "/" + *rel, std::ios::binary);
  std::ostringstream body;
  if (!file || !(body << file.rdbuf())) {
    Queue(id, c, ErrorResponse(404, "Not Found", request->path));
    return;
  }
  std::string response = Response(200, "OK", ContentType(*rel), body.str());
  if (request->method == "HEAD") response.resize(response.find("\r\n\r\n") + 4);
  Queue(id, c, std::move(response));
}

void WebServer::ReadFrames(int id, Connection& c) {
  while (!c.in.empty()) {
    Frame f;
    size_t used = 0;
    std::string why;
    const DecodeStatus st = DecodeFrame(c.in, options_.max_message_bytes, &f, &used, &why);
    if (st == DecodeStatus::kIncomplete) return;
    if (st == DecodeStatus::kProtocolError) {
      Close(id, "protocol error: " + why);
      return;
    }
    c.in.erase(0, used);
    switch (f.opcode) {
      case Opcode::kPing: Queue(id, c, EncodeFrame(Opcode::kPong, f.payload)); break;
      case Opcode::kPong: break;
      case Opcode::kClose: Close(id, "the browser closed the session"); return;
      case Opcode::kBinary: Close(id, "binary messages are not part of the protocol"); return;
      case Opcode::kText:
      case Opcode::kContinuation: {
        if ((f.opcode == Opcode::kText) == c.in_fragmented) {
          Close(id, "protocol error: unexpected continuation");
          return;
        }
        c.fragments += f.payload;
        c.in_fragmented = !f.fin;
        if (c.fragments.size() > options_.max_message_bytes) {
          Close(id, "message exceeds the limit");
          return;
        }
        if (f.fin) {
          std::string text;
          text.swap(c.fragments);
          if (handlers_.on_message) handlers_.on_message(id, text);
          if (connections_.find(id) == connections_.end()) return;
        }
        break;
      }
    }
  }
}

void WebServer::Write(Connection& c) {
  while (!c.out.empty()) {
    const ssize_t n = send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL);
    if (n <= 0) return;  // EAGAIN: later; an error shows up as POLLERR/POLLHUP
    c.out.erase(0, static_cast<size_t>(n));
  }
}

void WebServer::Queue(int id, Connection& c, std::string bytes) {
  if (c.out.size() + bytes.size() > options_.max_backlog_bytes) {
    ++dropped_slow_;
    Drop(id, "the browser does not keep up (more than " + std::to_string(options_.max_backlog_bytes >> 10) + " KiB queued)");
    return;
  }
  c.out += bytes;
  Write(c);
}

void WebServer::Send(int session, std::string_view text) {
  const auto it = connections_.find(session);
  if (it == connections_.end() || !it->second.websocket || it->second.closing) return;
  Queue(session, it->second, EncodeFrame(Opcode::kText, text));
}

void WebServer::Broadcast(std::string_view text) {
  const std::string frame = EncodeFrame(Opcode::kText, text);
  std::vector<int> ids;
  for (const auto& [id, c] : connections_) {
    if (c.websocket && !c.closing) ids.push_back(id);
  }
  for (const int id : ids) {
    const auto it = connections_.find(id);
    if (it != connections_.end()) Queue(id, it->second, frame);
  }
}

void WebServer::Close(int session, const std::string& why) {
  const auto it = connections_.find(session);
  if (it == connections_.end()) return;
  Connection& c = it->second;
  if (c.websocket && !c.closing) {
    std::string payload("\x03\xe8", 2);  // 1000, normal closure; the reason is for humans
    payload += why.substr(0, 120);
    c.out += EncodeFrame(Opcode::kClose, payload);
    Write(c);
    if (handlers_.on_close) handlers_.on_close(session, why);
  }
  c.websocket = false;
  c.closing = true;
}

void WebServer::Drop(int id, const std::string& why) {
  const auto it = connections_.find(id);
  if (it == connections_.end()) return;
  const bool was_session = it->second.websocket && !it->second.closing;
  close(it->second.fd);
  connections_.erase(it);
  if (was_session && handlers_.on_close) handlers_.on_close(id, why);
}

}  // namespace rotorlab::web
