#pragma once
// The HTTP/1.1 + WebSocket server of `rotorlab web`, on Boost.Beast and Asio: static files from
// one directory, and WebSocket sessions exchanging messages (the station's own protocol at /ws,
// foxglove.websocket.v1 wherever a client offers it). Single-threaded: Poll() runs it for a
// while, so the bridge serves DDS and clients from one thread.
//
// Not deniable by one address: every request head must be complete within
// Options::request_timeout_s of the connection's opening or of the previous response (a
// half-sent head is dropped), a WebSocket that sends nothing for idle_timeout_s (pinged at half of
// it) is closed, heads above max_head_bytes get 431, and one IP address holds at most
// max_per_address connections (more get 503) while others are still served.
// A slow or frozen client never stalls the others: what it cannot take is queued up to
// max_backlog_bytes, and then its session is dropped and counted.
//
// Not realtime-safe.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace rotorlab::web {

class WebServer {
 public:
  struct Options {
    std::string bind = "127.0.0.1";
    int port = 8080;                  ///< 0: any free port (see port())
    std::string root;                 ///< static files
    size_t max_message_bytes = 64 * 1024;
    size_t max_backlog_bytes = 4 << 20;
    size_t max_sessions = 64;         ///< WebSocket sessions in all
    size_t max_connections = 1024;    ///< connections in all (HTTP and WebSocket)
    size_t max_per_address = 16;      ///< connections from one IP address
    size_t max_head_bytes = 16 * 1024;
    double request_timeout_s = 10.0;  ///< a request head's time to arrive
    double idle_timeout_s = 30.0;     ///< a WebSocket's longest silence (a ping at half of it)
    /// After the last response of a connection, what the client still sends is read and dropped
    /// for this long (or until it closes, or linger_bytes), so that closing with unread request
    /// bytes does not reset the connection and destroy the response on its way (a 431 to a client
    /// still sending its 2 MB header; nginx calls this a lingering close).
    double linger_s = 2.0;
    size_t linger_bytes = 8 << 20;
    std::vector<std::string> subprotocols;  ///< WebSocket subprotocols accepted when offered
  };
  /// Who opened a session, and how.
  struct SessionInfo {
    std::string peer;         ///< "ip:port"
    std::string path, query;  ///< of the upgrade request
    std::string subprotocol;  ///< the one chosen, "" for the station's protocol at /ws
  };
  struct Handlers {
    std::function<void(int session, const SessionInfo& info)> on_open;
    std::function<void(int session, const std::string& data, bool binary)> on_message;
    std::function<void(int session, const std::string& why)> on_close;
  };

  /// Binds and listens. @throws std::runtime_error naming the address and the reason.
  WebServer(Options options, Handlers handlers);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  [[nodiscard]] int port() const noexcept;
  /// Serve for timeout_ms: accept, answer HTTP, hand over WebSocket messages, write what is queued.
  void Poll(int timeout_ms);
  /// Queue a message to one session / a text message to every session of the station's protocol
  /// (subprotocol "").
  void Send(int session, std::string_view data, bool binary = false);
  void Broadcast(std::string_view text);
  /// Close a session (a close frame with the reason); on_close is called now.
  void Close(int session, const std::string& why);
  [[nodiscard]] size_t sessions() const noexcept;
  [[nodiscard]] size_t connections() const noexcept;
  [[nodiscard]] uint64_t dropped_slow_sessions() const noexcept;
  [[nodiscard]] uint64_t refused_connections() const noexcept;  ///< over a limit, answered 503

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace rotorlab::web
