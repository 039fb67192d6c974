#include "rotorlab/web/server.hpp"

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <array>
#include <chrono>
#include <deque>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "head_of.hpp"
#include "rotorlab/web/routing.hpp"

namespace rotorlab::web {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {

std::chrono::steady_clock::duration Seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

http::response<http::string_body> Response(http::status status, std::string_view type, std::string body, bool keep_alive) {
  http::response<http::string_body> res{status, 11};
  res.set(http::field::server, "rotorlab");
  res.set(http::field::content_type, type);
  res.set(http::field::cache_control, "no-store");
  res.set("X-Content-Type-Options", "nosniff");
  res.keep_alive(keep_alive);
  res.body() = std::move(body);
  res.prepare_payload();
  return res;
}

http::response<http::string_body> ErrorResponse(int status, std::string_view reason, const std::string& why) {
  return Response(static_cast<http::status>(status), "text/plain; charset=utf-8", std::string(reason) + ": " + why + "\n", false);
}

}  // namespace

class HttpConnection;
class WsSession;

struct WebServer::Impl {
  bool shutting_down = false;  // before ioc: still there while ioc's pending handlers are destroyed
  asio::io_context ioc{1};
  Options options;
  Handlers handlers;
  std::unique_ptr<tcp::acceptor> acceptor;
  std::unique_ptr<asio::steady_timer> accept_retry;
  int port = 0;
  int next_id = 1;
  size_t connections = 0;
  std::map<std::string, size_t> per_address;
  std::map<int, std::shared_ptr<WsSession>> sessions;
  uint64_t dropped_slow = 0, refused = 0;

  void Accept();
  void OnAccept(beast::error_code ec, tcp::socket socket);
  ~Impl();
};

// A connection's share of the limits, held while it lives (moved from HTTP to its WebSocket).
class Slot {
 public:
  Slot(WebServer::Impl* server, std::string address) : server_(server), address_(std::move(address)) {
    ++server_->connections;
    ++server_->per_address[address_];
  }
  ~Slot() {
    if (server_->shutting_down) return;
    --server_->connections;
    const auto it = server_->per_address.find(address_);
    if (it != server_->per_address.end() && --it->second == 0) server_->per_address.erase(it);
  }
  Slot(const Slot&) = delete;
  Slot& operator=(const Slot&) = delete;
  [[nodiscard]] const std::string& address() const { return address_; }

 private:
  WebServer::Impl* server_;
  std::string address_;
};

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(WebServer::Impl* server, beast::tcp_stream stream, std::unique_ptr<Slot> slot, int id, WebServer::SessionInfo info)
      : server_(server), ws_(std::move(stream)), slot_(std::move(slot)), id_(id), info_(std::move(info)) {}

  void Start(http::request<http::empty_body> request) {
    beast::get_lowest_layer(ws_).expires_never();  // the WebSocket's own timeouts from here on
    websocket::stream_base::timeout timeouts{};
    timeouts.handshake_timeout = Seconds(server_->options.request_timeout_s);
    timeouts.idle_timeout = Seconds(server_->options.idle_timeout_s);
    timeouts.keep_alive_pings = true;
    ws_.set_option(timeouts);
    ws_.read_message_max(server_->options.max_message_bytes);
    ws_.auto_fragment(false);  // one frame per message, as the hand-written server sent them
    const std::string subprotocol = info_.subprotocol;
    ws_.set_option(websocket::stream_base::decorator([subprotocol](websocket::response_type& res) {
      res.set(http::field::server, "rotorlab");
      if (!subprotocol.empty()) res.set(http::field::sec_websocket_protocol, subprotocol);
    }));
    request_ = std::move(request);
    ws_.async_accept(request_, [self = shared_from_this()](beast::error_code ec) { self->OnAccepted(ec); });
  }

  void Send(std::string_view data, bool binary) { Queue(std::make_shared<const std::string>(data), binary); }

  void Queue(std::shared_ptr<const std::string> data, bool binary) {
    if (!open_) return;
    if (queued_bytes_ + data->size() > server_->options.max_backlog_bytes) {
      ++server_->dropped_slow;
      Drop("the client does not keep up (more than " + std::to_string(server_->options.max_backlog_bytes >> 10) + " KiB queued)");
      return;
    }
    queued_bytes_ += data->size();
    out_.push_back({std::move(data), binary});
    if (!writing_) WriteNext();
  }

  /// A close frame with the reason once what is being written is out; on_close now.
  void Close(const std::string& why) {
    if (!open_) return;
    Ended(why);
    out_.clear();
    close_reason_ = why.substr(0, 120);
    close_pending_ = true;
    if (!writing_) SendClose();
  }

  [[nodiscard]] const WebServer::SessionInfo& info() const { return info_; }
  [[nodiscard]] bool open() const { return open_; }
  void Abort() {
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
  }

 private:
  struct Out {
    std::shared_ptr<const std::string> data;
    bool binary;
  };

  void OnAccepted(beast::error_code ec) {
    if (ec || server_->shutting_down) return;  // Beast has answered a bad handshake itself
    open_ = true;
    server_->sessions[id_] = shared_from_this();
    if (server_->handlers.on_open) server_->handlers.on_open(id_, info_);
    Read();
  }

  void Read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, size_t) {
      if (self->server_->shutting_down) return;
      if (ec) {
        self->Ended(ec == websocket::error::closed ? "the client closed the session" : ec.message());
        return;
      }
      const std::string data = beast::buffers_to_string(self->in_.data());
      self->in_.consume(self->in_.size());
      if (self->open_ && self->server_->handlers.on_message) self->server_->handlers.on_message(self->id_, data, self->ws_.got_binary());
      if (self->open_) self->Read();  // after Close(), async_close reads the client's close frame itself
    });
  }

  void WriteNext() {
    if (out_.empty()) {
      if (close_pending_) SendClose();
      return;
    }
    writing_ = true;
    ws_.binary(out_.front().binary);
    ws_.async_write(asio::buffer(*out_.front().data), [self = shared_from_this()](beast::error_code ec, size_t) {
      self->writing_ = false;
      if (self->server_->shutting_down) return;
      if (ec) {
        self->Ended(ec.message());
        self->Abort();
        return;
      }
      if (!self->out_.empty()) {
        self->queued_bytes_ -= self->out_.front().data->size();
        self->out_.pop_front();
      }
      self->WriteNext();
    });
  }

  void SendClose() {
    close_pending_ = false;
    ws_.async_close(websocket::close_reason(websocket::close_code::normal, close_reason_), [self = shared_from_this()](beast::error_code) {});
  }

  // The session is over for the bridge: reported once, whatever ends it.
  void Ended(const std::string& why) {
    if (!open_) return;
    open_ = false;
    auto keep = shared_from_this();
    server_->sessions.erase(id_);
    if (server_->handlers.on_close) server_->handlers.on_close(id_, why);
  }

  void Drop(const std::string& why) {
    Ended(why);
    out_.clear();
    Abort();
  }

  WebServer::Impl* server_;
  websocket::stream<beast::tcp_stream> ws_;
  std::unique_ptr<Slot> slot_;
  int id_;
  WebServer::SessionInfo info_;
  http::request<http::empty_body> request_;
  beast::flat_buffer in_;
  std::deque<Out> out_;
  size_t queued_bytes_ = 0;
  bool open_ = false, writing_ = false, close_pending_ = false;
  std::string close_reason_;
};

class HttpConnection : public std::enable_shared_from_this<HttpConnection> {
 public:
  HttpConnection(WebServer::Impl* server, tcp::socket socket, std::unique_ptr<Slot> slot, std::string peer)
      : server_(server), stream_(std::move(socket)), slot_(std::move(slot)), peer_(std::move(peer)), buffer_(server->options.max_head_bytes + 4096) {}

  void ReadHead() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(server_->options.max_head_bytes));
    parser_->eager(false);
    stream_.expires_after(Seconds(server_->options.request_timeout_s));
    http::async_read_header(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, size_t) { self->OnHead(ec); });
  }

 private:
  void OnHead(beast::error_code ec) {
    if (server_->shutting_down) return;
    if (ec == http::error::header_limit || ec == beast::http::error::buffer_overflow) {
      Answer(ErrorResponse(431, "Request Header Fields Too Large", "the request head exceeds " + std::to_string(server_->options.max_head_bytes >> 10) + " KiB"));
      return;
    }
    if (ec == beast::error::timeout || ec == http::error::end_of_stream || ec == asio::error::eof || ec == asio::error::connection_reset) return Shut();
    if (ec) {
      Answer(ErrorResponse(400, "Bad Request", "malformed request (" + ec.message() + ")"));
      return;
    }
    const RequestHead head = HeadOf(*parser_);
    const Route route = RouteRequest(head, server_->options.subprotocols);
    switch (route.kind) {
      case Route::Kind::kRefused: Answer(ErrorResponse(route.status, route.reason, route.why)); return;
      case Route::Kind::kWebSocket: {
        if (server_->sessions.size() >= server_->options.max_sessions) {
          ++server_->refused;
          Answer(ErrorResponse(503, "Service Unavailable", "too many sessions"));
          return;
        }
        const int id = server_->next_id++;
        auto session = std::make_shared<WsSession>(server_, std::move(stream_), std::move(slot_), id,
                                                   WebServer::SessionInfo{peer_, route.path, route.query, route.subprotocol});
        session->Start(parser_->release());
        return;
      }
      case Route::Kind::kFile: break;
    }
    std::ifstream file(server_->options.root + "/" + route.file, std::ios::binary);
    std::ostringstream body;
    if (!file || !(body << file.rdbuf())) {
      Answer(ErrorResponse(404, "Not Found", route.path));
      return;
    }
    auto res = Response(http::status::ok, ContentType(route.file), body.str(), head.keep_alive && !head.has_body);
    if (route.head_only) res.body().clear();  // Content-Length stays that of the file
    Answer(std::move(res));
  }

  void Answer(http::response<http::string_body> res) {
    auto message = std::make_shared<http::response<http::string_body>>(std::move(res));
    stream_.expires_after(Seconds(server_->options.request_timeout_s));
    http::async_write(stream_, *message, [self = shared_from_this(), message](beast::error_code ec, size_t) {
      if (self->server_->shutting_down) return;
      if (ec) return self->Shut();
      if (!message->keep_alive()) return self->Linger();
      self->ReadHead();  // the next request on the same connection, within the same time
    });
  }

  // The response is out: send FIN, then drop what the client still sends until it closes, for
  // at most linger_s and linger_bytes (Options), and close then.
  void Linger() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    stream_.expires_after(Seconds(server_->options.linger_s));
    DropInput();
  }
  void DropInput() {
    stream_.async_read_some(asio::buffer(drain_), [self = shared_from_this()](beast::error_code ec, size_t n) {
      if (self->server_->shutting_down) return;
      self->lingered_bytes_ += n;
      if (ec || self->lingered_bytes_ > self->server_->options.linger_bytes) return self->Shut();
      self->DropInput();
    });
  }

  void Shut() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
    stream_.close();
  }

  WebServer::Impl* server_;
  beast::tcp_stream stream_;
  std::unique_ptr<Slot> slot_;
  std::string peer_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::empty_body>> parser_;
  std::array<char, 4096> drain_;  // what a lingering close reads and drops (buffer_'s limit is the head's)
  size_t lingered_bytes_ = 0;
};

void WebServer::Impl::Accept() {
  acceptor->async_accept(ioc, [this](beast::error_code ec, tcp::socket socket) { OnAccept(ec, std::move(socket)); });
}

void WebServer::Impl::OnAccept(beast::error_code ec, tcp::socket socket) {
  if (shutting_down) return;
  if (ec) {
    // Out of descriptors or the like: try again shortly instead of spinning.
    accept_retry->expires_after(std::chrono::milliseconds(100));
    accept_retry->async_wait([this](beast::error_code) {
      if (!shutting_down) Accept();
    });
    return;
  }
  beast::error_code ignored;
  const tcp::endpoint remote = socket.remote_endpoint(ignored);
  const std::string address = remote.address().to_string();
  const auto held = per_address.find(address);
  if (connections >= options.max_connections || (held != per_address.end() && held->second >= options.max_per_address)) {
    // Refused at once, without reading: a best-effort 503 on the still-empty send buffer.
    ++refused;
    std::ostringstream text;
    text << ErrorResponse(503, "Service Unavailable",
                          connections >= options.max_connections ? "too many connections" : "too many connections from " + address);
    const std::string bytes = text.str();
    socket.non_blocking(true, ignored);
    socket.write_some(asio::buffer(bytes), ignored);
    socket.shutdown(tcp::socket::shutdown_both, ignored);
    socket.close(ignored);
  } else {
    auto slot = std::make_unique<Slot>(this, address);
    std::make_shared<HttpConnection>(this, std::move(socket), std::move(slot), address + ":" + std::to_string(remote.port()))->ReadHead();
  }
  Accept();
}

WebServer::Impl::~Impl() {
  shutting_down = true;
  for (auto& [id, s] : sessions) s->Abort();
  sessions.clear();
  accept_retry.reset();
  acceptor.reset();
  // The io_context goes after the members declared below it: its pending handlers, and the
  // connections they hold, are destroyed without being called (they look at shutting_down only).
}

WebServer::WebServer(Options options, Handlers handlers) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->handlers = std::move(handlers);
  beast::error_code ec;
  const auto address = asio::ip::make_address(impl_->options.bind, ec);
  if (ec) throw std::runtime_error("--bind " + impl_->options.bind + ": not an IP address");
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(impl_->options.port));
  impl_->acceptor = std::make_unique<tcp::acceptor>(impl_->ioc);
  impl_->accept_retry = std::make_unique<asio::steady_timer>(impl_->ioc);
  auto& a = *impl_->acceptor;
  if (!a.open(endpoint.protocol(), ec)) a.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(endpoint, ec);
  if (!ec) a.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error("cannot listen on " + impl_->options.bind + ":" + std::to_string(impl_->options.port) + ": " + ec.message());
  impl_->port = a.local_endpoint().port();
  impl_->Accept();
}

WebServer::~WebServer() = default;

int WebServer::port() const noexcept { return impl_->port; }
size_t WebServer::sessions() const noexcept { return impl_->sessions.size(); }
size_t WebServer::connections() const noexcept { return impl_->connections; }
uint64_t WebServer::dropped_slow_sessions() const noexcept { return impl_->dropped_slow; }
uint64_t WebServer::refused_connections() const noexcept { return impl_->refused; }

void WebServer::Poll(int timeout_ms) {
  if (impl_->ioc.stopped()) impl_->ioc.restart();
  impl_->ioc.run_for(std::chrono::milliseconds(timeout_ms));
}

void WebServer::Send(int session, std::string_view data, bool binary) {
  const auto it = impl_->sessions.find(session);
  if (it != impl_->sessions.end()) it->second->Send(data, binary);
}

void WebServer::Broadcast(std::string_view text) {
  const auto shared = std::make_shared<const std::string>(text);
  std::vector<std::shared_ptr<WsSession>> targets;
  for (const auto& [id, s] : impl_->sessions) {
    if (s->info().subprotocol.empty()) targets.push_back(s);
  }
  for (const auto& s : targets) s->Queue(shared, false);
}

void WebServer::Close(int session, const std::string& why) {
  const auto it = impl_->sessions.find(session);
  if (it == impl_->sessions.end()) return;
  const auto s = it->second;
  s->Close(why);
}

}  // namespace rotorlab::web
