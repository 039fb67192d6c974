#pragma once
// A small single-threaded HTTP/1.1 + WebSocket server for `rotorlab web`: static files from one
// directory, and WebSocket sessions at /ws exchanging text messages. poll()-driven and
// non-blocking, so the bridge can serve DDS and browsers from one thread.
//
// Not realtime-safe. A slow or frozen browser never stalls the others: what it cannot take is
// queued up to Options::max_backlog_bytes, and then the session is closed and counted.

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>

namespace rotorlab::web {

class WebServer {
 public:
  struct Options {
    std::string bind = "127.0.0.1";
    int port = 8080;                  ///< 0: any free port (see port())
    std::string root;                 ///< static files
    size_t max_message_bytes = 64 * 1024;
    size_t max_backlog_bytes = 4 << 20;
    size_t max_sessions = 64;
  };
  struct Handlers {
    std::function<void(int session, const std::string& peer)> on_open;
    std::function<void(int session, const std::string& text)> on_message;
    std::function<void(int session, const std::string& why)> on_close;
  };

  /// Binds and listens. @throws std::runtime_error naming the address and errno.
  WebServer(Options options, Handlers handlers);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  [[nodiscard]] int port() const noexcept { return port_; }
  /// Serve for up to timeout_ms: accept, answer HTTP, upgrade, read frames, write what is queued.
  void Poll(int timeout_ms);
  /// Queue a text message to one session / to every session.
  void Send(int session, std::string_view text);
  void Broadcast(std::string_view text);
  /// Send a close frame and drop the session.
  void Close(int session, const std::string& why);
  [[nodiscard]] size_t sessions() const noexcept;
  [[nodiscard]] uint64_t dropped_slow_sessions() const noexcept { return dropped_slow_; }

 private:
  struct Connection {
    int fd = -1;
    bool websocket = false;
    bool closing = false;      // close once the output is written
    std::string peer;
    std::string in, out;
    std::string fragments;     // a fragmented text message so far
    bool in_fragmented = false;
  };
  void Accept();
  void Read(int id, Connection& c);
  void ServeHttp(int id, Connection& c, size_t head_end);
  void ReadFrames(int id, Connection& c);
  void Write(Connection& c);
  void Drop(int id, const std::string& why);
  void Queue(int id, Connection& c, std::string bytes);

  Options options_;
  Handlers handlers_;
  int listen_fd_ = -1;
  int port_ = 0;
  int next_id_ = 1;
  std::map<int, Connection> connections_;
  uint64_t dropped_slow_ = 0;
};

}  // namespace rotorlab::web
