// WebServer over real loopback sockets: static files and their refusals, the WebSocket handshake
// (and its Origin check), messages both ways, and a browser that stops reading being dropped
// without stalling the others.
#include "rotorlab/web/server.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "rotorlab/web/websocket.hpp"

namespace rotorlab::web {
namespace {

class Client {
 public:
  explicit Client(int port) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    EXPECT_EQ(connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  }
  ~Client() { close(fd_); }
  void Write(const std::string& s) { ASSERT_EQ(send(fd_, s.data(), s.size(), MSG_NOSIGNAL), static_cast<ssize_t>(s.size())); }
  // Read until pred(buffer) holds or the server closes, pumping the server meanwhile.
  std::string ReadUntil(WebServer& server, const std::function<bool(const std::string&)>& pred) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!pred(in_) && std::chrono::steady_clock::now() < until) {
      server.Poll(5);
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 5) > 0) {
        char buf[65536];
        const ssize_t n = read(fd_, buf, sizeof buf);
        if (n <= 0) break;
        in_.append(buf, static_cast<size_t>(n));
      }
    }
    return in_;
  }
  void Clear() { in_.clear(); }
  [[nodiscard]] int fd() const { return fd_; }

 private:
  int fd_ = -1;
  std::string in_;
};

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

struct Fixture {
  std::string root;
  std::vector<std::string> messages;
  std::vector<int> opened, closed;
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
        server(WebServer::Options{"127.0.0.1", 0, root, 64 * 1024, backlog, 64},
               WebServer::Handlers{[this](int id, const std::string&) { opened.push_back(id); },
                                   [this](int, const std::string& text) { messages.push_back(text); },
                                   [this](int id, const std::string&) { closed.push_back(id); }}) {}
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
       }) {
    Client client(f.server.port());
    client.Write(c.request);
    EXPECT_NE(client.ReadUntil(f.server, Has(c.expect)).find(c.expect), std::string::npos) << c.request;
  }
  Client body(f.server.port());
  body.Write("GET / HTTP/1.1\r\n\r\n");
  EXPECT_NE(body.ReadUntil(f.server, Has("</h1>")).find("<h1>rotorlab</h1>"), std::string::npos);
  EXPECT_TRUE(f.opened.empty()) << "no request above was a valid upgrade";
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
  EXPECT_EQ(frame, EncodeFrame(Opcode::kText, "hello browser"));

  // An unmasked frame is a protocol error: the server closes the session.
  c.Write(EncodeFrame(Opcode::kText, "x"));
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

}  // namespace
}  // namespace rotorlab::web
