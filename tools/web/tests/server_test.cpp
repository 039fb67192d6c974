// WebServer (Boost.Beast) over real loopback sockets: static files and their refusals, the
// WebSocket handshake (its Origin check, its subprotocol), messages both ways, a browser that stops
// reading dropped without stalling the others, and the limits that keep one address from denying
// the others: half-sent heads timed out, a per-address connection limit, 431 for huge heads, pings.
#include "rotorlab/web/server.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <cstdio>
#include <memory>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>


namespace rotorlab::web {
namespace {

class Client {
 public:
  explicit Client(int port, const char* from = nullptr) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    if (from != nullptr) {  // another loopback address as the source: another visitor
      sockaddr_in src{};
      src.sin_family = AF_INET;
      inet_pton(AF_INET, from, &src.sin_addr);
      EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&src), sizeof src), 0);
    }
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    EXPECT_EQ(connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  }
  ~Client() { close(fd_); }
  void Write(const std::string& s) { ASSERT_EQ(send(fd_, s.data(), s.size(), MSG_NOSIGNAL), static_cast<ssize_t>(s.size())); }
  // Read until pred(buffer) holds or the server closes, pumping the server meanwhile.
  std::string ReadUntil(WebServer& server, const std::function<bool(const std::string&)>& pred, double timeout_s = 5.0) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!pred(in_) && std::chrono::steady_clock::now() < until) {
      server.Poll(5);
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 5) > 0) {
        char buf[65536];
        const ssize_t n = read(fd_, buf, sizeof buf);
        if (n <= 0) {
          closed_ = true;
          break;
        }
        in_.append(buf, static_cast<size_t>(n));
      }
    }
    return in_;
  }
  [[nodiscard]] bool closed() const { return closed_; }
  void Clear() { in_.clear(); }
  [[nodiscard]] int fd() const { return fd_; }

 private:
  int fd_ = -1;
  bool closed_ = false;
  std::string in_;
};

// Pump the server until pred holds (or 5 s).
void PollUntil(WebServer& server, const std::function<bool()>& pred, double timeout_s = 5.0) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!pred() && std::chrono::steady_clock::now() < until) server.Poll(5);
}

std::string Upgrade(const std::string& extra = "") {
  return "GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
         "Sec-WebSocket-Version: 13\r\n" + extra + "\r\n";
}

std::string Masked(std::string_view text) {
  std::string f;
  f.push_back(static_cast<char>(0x81));
  f.push_back(static_cast<char>(0x80 | text.size()));
  const char mask[4] = {1, 2, 3, 4};
  f.append(mask, 4);
  for (size_t i = 0; i < text.size(); ++i) f.push_back(static_cast<char>(text[i] ^ mask[i % 4]));
  return f;
}

WebServer::Options TestOptions(const std::string& root, size_t backlog) {
  WebServer::Options o;
  o.bind = "127.0.0.1";  // a client bound to 127.0.0.2 is another visitor
  o.port = 0;
  o.root = root;
  o.max_backlog_bytes = backlog;
  o.request_timeout_s = 2.0;
  o.idle_timeout_s = 1.0;
  o.subprotocols = {"foxglove.websocket.v1"};
  return o;
}

struct Fixture {
  std::string root;
  std::vector<std::string> messages;
  std::vector<int> opened, closed;
  std::vector<WebServer::SessionInfo> infos;
  std::vector<std::string> close_reasons;
  WebServer server;
  static std::string MakeRoot() {
    char templ[] = "/tmp/rotorlab-web-test.XXXXXX";
    const std::string dir = mkdtemp(templ);
    std::ofstream(dir + "/index.html") << "<h1>rotorlab</h1>";
    std::ofstream(dir + "/app.js") << "let x = 1;";
    return dir;
  }
  explicit Fixture(size_t backlog = 4 << 20)
      : root(MakeRoot()),
        server(TestOptions(root, backlog), WebServer::Handlers{[this](int id, const WebServer::SessionInfo& info) {
                                                                 opened.push_back(id);
                                                                 infos.push_back(info);
                                                               },
                                                               [this](int, const std::string& text, bool) { messages.push_back(text); },
                                                               [this](int id, const std::string& why) {
                                                                 closed.push_back(id);
                                                                 close_reasons.push_back(why);
                                                               }}) {}
  ~Fixture() { std::filesystem::remove_all(root); }
};

auto Has(const std::string& what) {
  return [what](const std::string& s) { return s.find(what) != std::string::npos; };
}

TEST(WebServer, ServesFilesAndRefusesWhatItShould) {
  Fixture f;
  struct Case {
    std::string request, expect;
  };
  for (const Case& c : std::vector<Case>{
           {"GET / HTTP/1.1\r\nHost: x\r\n\r\n", "HTTP/1.1 200 OK"},
           {"GET /app.js HTTP/1.1\r\nHost: x\r\n\r\n", "application/javascript"},
           {"GET /missing.html HTTP/1.1\r\n\r\n", "404 Not Found"},
           {"GET /../etc/passwd HTTP/1.1\r\n\r\n", "400 Bad Request"},
           {"POST / HTTP/1.1\r\nContent-Length: 0\r\n\r\n", "405 Method Not Allowed"},
           {"GET /ws HTTP/1.1\r\nHost: x\r\n\r\n", "missing Upgrade: websocket"},
           {Upgrade("Origin: http://evil.example\r\n"), "403 Forbidden"},
           {"GET / HTTP/1.1\r\nX-Big: " + std::string(2 << 20, 'a') + "\r\n\r\n", "431 Request Header Fields Too Large"},
           {"NOT HTTP\r\n\r\n", "400 Bad Request"},
       }) {
    Client client(f.server.port());
    client.Write(c.request);
    EXPECT_NE(client.ReadUntil(f.server, Has(c.expect)).find(c.expect), std::string::npos) << c.request;
  }
  Client body(f.server.port());
  body.Write("GET / HTTP/1.1\r\n\r\n");
  EXPECT_NE(body.ReadUntil(f.server, Has("</h1>")).find("<h1>rotorlab</h1>"), std::string::npos);
  // Keep-alive: a second request on the same connection is answered too.
  body.Clear();
  body.Write("GET /app.js HTTP/1.1\r\nConnection: close\r\n\r\n");
  EXPECT_NE(body.ReadUntil(f.server, Has("let x = 1;")).find("let x = 1;"), std::string::npos);
  Client head(f.server.port());
  head.Write("HEAD / HTTP/1.1\r\nConnection: close\r\n\r\n");
  const std::string answer = head.ReadUntil(f.server, [&](const std::string&) { return head.closed(); });
  EXPECT_NE(answer.find("Content-Length: 17"), std::string::npos) << answer;
  EXPECT_EQ(answer.find("<h1>"), std::string::npos) << "HEAD has no body";
  EXPECT_TRUE(f.opened.empty()) << "no request above was a valid upgrade";
}

TEST(WebServer, AClientStillSendingAHugeHeadReadsItsRefusalWithoutAReset) {
  // The server answers 431 after 16 KiB while the client has 2 MB to send. Closing then, with the
  // rest unread, would make the kernel reset the connection: the client's next send fails and the
  // 431 it has not read yet may be destroyed. The server lingers instead: it sends FIN and drops
  // what still comes until the client closes.
  Fixture f;
  Client c(f.server.port());
  c.Write("GET / HTTP/1.1\r\nX-Big: " + std::string(64 << 10, 'a'));
  EXPECT_NE(c.ReadUntil(f.server, Has("431 Request Header Fields Too Large")).find("431"), std::string::npos);
  const std::string rest(2 << 20, 'a');
  size_t sent = 0;
  int send_errno = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (sent < rest.size() && send_errno == 0 && std::chrono::steady_clock::now() < until) {
    const ssize_t n = send(c.fd(), rest.data() + sent, rest.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) sent += static_cast<size_t>(n);
    else if (errno != EAGAIN && errno != EWOULDBLOCK) send_errno = errno;
    f.server.Poll(1);
  }
  EXPECT_EQ(send_errno, 0) << "the rest of the head was refused: " << std::strerror(send_errno);
  EXPECT_EQ(sent, rest.size());
  ASSERT_EQ(shutdown(c.fd(), SHUT_WR), 0);
  // The server closes in turn: end of file, not a reset.
  ssize_t n = 1;
  int read_errno = 0;
  const auto until_closed = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (n != 0 && read_errno == 0 && std::chrono::steady_clock::now() < until_closed) {
    f.server.Poll(5);
    char buf[4096];
    n = recv(c.fd(), buf, sizeof buf, MSG_DONTWAIT);
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) read_errno = errno;
  }
  EXPECT_EQ(read_errno, 0) << std::strerror(read_errno);
  EXPECT_EQ(n, 0) << "the server closed after the client";
}

TEST(WebServer, MessagesBothWaysOverAWebSocket) {
  Fixture f;
  Client c(f.server.port());
  c.Write(Upgrade("Origin: http://127.0.0.1\r\n"));
  const std::string head = c.ReadUntil(f.server, Has("\r\n\r\n"));
  EXPECT_NE(head.find("101 Switching Protocols"), std::string::npos) << head;
  EXPECT_NE(head.find("Sec-WebSocket-Accept: s3pPLMBiTxaQ9kYGzzhZRbK+xOo="), std::string::npos) << head;
  ASSERT_EQ(f.opened.size(), 1U);
  EXPECT_EQ(f.server.sessions(), 1U);

  c.Write(Masked("{\"type\":\"auth\"}"));
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (f.messages.empty() && std::chrono::steady_clock::now() < until) f.server.Poll(5);
  ASSERT_EQ(f.messages.size(), 1U);
  EXPECT_EQ(f.messages[0], "{\"type\":\"auth\"}");

  c.Clear();
  f.server.Send(f.opened[0], "hello browser");
  const std::string frame = c.ReadUntil(f.server, [](const std::string& s) { return s.size() >= 15; });
  EXPECT_EQ(frame, std::string("\x81\x0dhello browser")) << "one final text frame, unmasked";
  EXPECT_EQ(f.infos[0].subprotocol, "");
  EXPECT_EQ(f.infos[0].path, "/ws");

  // An unmasked frame is a protocol error: the server closes the session.
  c.Write(std::string("\x81\x01x", 3));
  const auto until2 = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (f.closed.empty() && std::chrono::steady_clock::now() < until2) f.server.Poll(5);
  EXPECT_EQ(f.closed.size(), 1U);
}

TEST(WebServer, ABrowserThatStopsReadingIsDroppedAndTheOthersKeepTheirStream) {
  Fixture f(256 * 1024);
  Client frozen(f.server.port()), live(f.server.port());
  for (Client* c : {&frozen, &live}) {
    c->Write(Upgrade());
    c->ReadUntil(f.server, Has("\r\n\r\n"));
  }
  ASSERT_EQ(f.server.sessions(), 2U);
  int small = 4096;
  setsockopt(frozen.fd(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  const std::string chunk(65536, 'x');
  size_t live_bytes = 0;
  for (int i = 0; i < 400 && f.server.dropped_slow_sessions() == 0; ++i) {
    f.server.Broadcast(chunk);  // up to 26 MB: beyond loopback socket buffers (autotuned to a few MB) and the 256 KiB backlog
    live_bytes = live.ReadUntil(f.server, [&](const std::string& s) { return s.size() >= static_cast<size_t>(i + 1) * chunk.size(); }).size();
  }
  EXPECT_EQ(f.server.dropped_slow_sessions(), 1U);
  EXPECT_EQ(f.server.sessions(), 1U) << "the live browser stays";
  EXPECT_GT(live_bytes, 256U * 1024U) << "the live browser kept receiving past the frozen one's limit";
}

TEST(WebServer, AnOfferedSubprotocolIsChosenOnAnyPath) {
  Fixture f;
  Client c(f.server.port());
  c.Write("GET /?token=abc HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
          "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n");
  const std::string head = c.ReadUntil(f.server, Has("\r\n\r\n"));
  EXPECT_NE(head.find("101 Switching Protocols"), std::string::npos) << head;
  EXPECT_NE(head.find("Sec-WebSocket-Protocol: foxglove.websocket.v1"), std::string::npos) << head;
  PollUntil(f.server, [&] { return !f.infos.empty(); });
  ASSERT_EQ(f.infos.size(), 1U);
  EXPECT_EQ(f.infos[0].subprotocol, "foxglove.websocket.v1");
  EXPECT_EQ(f.infos[0].query, "token=abc");
  // Broadcast is the station's protocol: not sent to a Foxglove session.
  c.Clear();
  f.server.Broadcast("station only");
  EXPECT_EQ(c.ReadUntil(f.server, Has("station only"), 0.3).find("station only"), std::string::npos);
}

TEST(WebServer, ASilentWebSocketIsPingedThenClosed) {
  Fixture f;  // idle timeout 1 s: a ping after 0.5 s, closed after 1 s without an answer
  Client c(f.server.port());
  c.Write(Upgrade());
  c.ReadUntil(f.server, Has("\r\n\r\n"));
  c.Clear();
  const std::string ping = c.ReadUntil(f.server, [](const std::string& s) { return !s.empty(); }, 3.0);
  ASSERT_FALSE(ping.empty());
  EXPECT_EQ(static_cast<unsigned char>(ping[0]), 0x89U) << "a ping frame";
  PollUntil(f.server, [&] { return !f.closed.empty(); }, 5.0);
  ASSERT_EQ(f.closed.size(), 1U) << "a client that never answers is closed";
  EXPECT_EQ(f.server.sessions(), 0U);
}

TEST(WebServer, HalfSentHeadsFromOneAddressDoNotDenyAnother) {
  Fixture f;  // request timeout 2 s, 16 connections per address
  std::vector<std::unique_ptr<Client>> half_open;
  for (int i = 0; i < 200; ++i) {
    half_open.push_back(std::make_unique<Client>(f.server.port(), "127.0.0.1"));
    half_open.back()->Write("GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n");  // never the blank line
    f.server.Poll(1);
  }
  PollUntil(f.server, [&] { return f.server.refused_connections() >= 184; });
  EXPECT_EQ(f.server.refused_connections(), 184U) << "all but 16 of one address refused at once";
  EXPECT_EQ(f.server.connections(), 16U);

  // Another visitor, meanwhile: the page and a WebSocket session.
  Client viewer(f.server.port(), "127.0.0.2");
  viewer.Write("GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  const std::string page = viewer.ReadUntil(f.server, Has("</h1>"));
  EXPECT_NE(page.find("HTTP/1.1 200 OK"), std::string::npos) << page.substr(0, 200);
  Client ws(f.server.port(), "127.0.0.2");
  ws.Write(Upgrade());
  EXPECT_NE(ws.ReadUntil(f.server, Has("\r\n\r\n")).find("101 Switching Protocols"), std::string::npos);

  // The half-sent heads are dropped at the request timeout, and the address is served again.
  const auto t0 = std::chrono::steady_clock::now();
  PollUntil(f.server, [&] { return f.server.connections() <= 1; }, 6.0);
  const double held_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LE(f.server.connections(), 1U) << "only the WebSocket session is left";
  std::printf("[ figure ] 16 half-sent heads dropped %.2f s after the last one (request timeout 2 s)\n", held_s);
  Client again(f.server.port(), "127.0.0.1");
  again.Write("GET / HTTP/1.1\r\nConnection: close\r\n\r\n");
  EXPECT_NE(again.ReadUntil(f.server, Has("</h1>")).find("200 OK"), std::string::npos);
}

}  // namespace
}  // namespace rotorlab::web
