// What `rotorlab web` answers to a request head: Beast's parse of the head (and its limits), the
// route (file, WebSocket and which protocol, refusal), and the static file path guard.
#include "rotorlab/web/routing.hpp"

#include <gtest/gtest.h>

namespace rotorlab::web {
namespace {

const std::vector<std::string> kSpoken{"foxglove.websocket.v1"};

RequestHead Parsed(const std::string& bytes) {
  int status = -1;
  std::string why;
  const auto head = ParseRequestHead(bytes, 16 * 1024, &status, &why);
  EXPECT_TRUE(head) << bytes << ": " << status << " " << why;
  return head.value_or(RequestHead{});
}

TEST(Routing, ParsesAHeadWithBeast) {
  const RequestHead h = Parsed("GET /ws?token=abc HTTP/1.1\r\nHost: 127.0.0.1:8080\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                               "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
                               "Sec-WebSocket-Protocol: other.v2, foxglove.websocket.v1\r\nOrigin: http://127.0.0.1:8080\r\n\r\n");
  EXPECT_EQ(h.method, "GET");
  EXPECT_EQ(h.target, "/ws?token=abc");
  EXPECT_EQ(h.host, "127.0.0.1:8080");
  EXPECT_TRUE(h.websocket_upgrade);
  EXPECT_EQ(h.subprotocols, (std::vector<std::string>{"other.v2", "foxglove.websocket.v1"}));
  EXPECT_TRUE(h.keep_alive);
  EXPECT_FALSE(h.has_body);
  EXPECT_FALSE(Parsed("GET / HTTP/1.1\r\nConnection: close\r\n\r\n").keep_alive);
  EXPECT_TRUE(Parsed("POST / HTTP/1.1\r\nContent-Length: 3\r\n\r\nabc").has_body);
}

TEST(Routing, SaysWhatIsWrongWithAHead) {
  int status = -1;
  std::string why;
  EXPECT_FALSE(ParseRequestHead("GET / HTTP/1.1\r\nHost: x\r\n", 16 * 1024, &status, &why));
  EXPECT_EQ(status, 0) << "incomplete: wait for more";
  EXPECT_FALSE(ParseRequestHead("GET / HTTP/1.1\r\nX-Long: " + std::string(20000, 'a'), 16 * 1024, &status, &why));
  EXPECT_EQ(status, 431) << "a head above the limit, before its end: " << why;
  EXPECT_FALSE(ParseRequestHead("GET / HTTP/1.1\r\nX-Long: " + std::string(20000, 'a') + "\r\n\r\n", 16 * 1024, &status, &why));
  EXPECT_EQ(status, 431) << "a complete head above the limit: " << why;
  EXPECT_FALSE(ParseRequestHead("NOT A REQUEST\r\n\r\n", 16 * 1024, &status, &why));
  EXPECT_EQ(status, 400) << why;
}

TEST(Routing, RoutesFilesWebSocketsAndRefusals) {
  RequestHead get;
  get.method = "GET";
  get.target = "/app.js?v=2";
  Route r = RouteRequest(get, kSpoken);
  EXPECT_EQ(r.kind, Route::Kind::kFile);
  EXPECT_EQ(r.file, "app.js");
  EXPECT_EQ(r.query, "v=2");

  RequestHead ws = get;
  ws.target = "/ws";
  ws.websocket_upgrade = true;
  r = RouteRequest(ws, kSpoken);
  EXPECT_EQ(r.kind, Route::Kind::kWebSocket);
  EXPECT_EQ(r.subprotocol, "") << "the station's own protocol";

  RequestHead fox = ws;
  fox.target = "/?token=secret";
  fox.subprotocols = {"x", "foxglove.websocket.v1"};
  r = RouteRequest(fox, kSpoken);
  EXPECT_EQ(r.kind, Route::Kind::kWebSocket);
  EXPECT_EQ(r.subprotocol, "foxglove.websocket.v1");
  EXPECT_EQ(QueryValue(r.query, "token"), "secret");

  RequestHead other = fox;
  other.subprotocols = {"x"};
  r = RouteRequest(other, kSpoken);
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.why.find("foxglove.websocket.v1"), std::string::npos) << r.why;

  RequestHead evil = ws;
  evil.host = "127.0.0.1:8080";
  evil.origin = "http://evil.example";
  EXPECT_EQ(RouteRequest(evil, kSpoken).status, 403);
  evil.origin = "http://127.0.0.1:8080";
  EXPECT_EQ(RouteRequest(evil, kSpoken).kind, Route::Kind::kWebSocket);

  RequestHead post = get;
  post.method = "POST";
  EXPECT_EQ(RouteRequest(post, kSpoken).status, 405);
  RequestHead plain_ws = get;
  plain_ws.target = "/ws";
  EXPECT_NE(RouteRequest(plain_ws, kSpoken).why.find("missing Upgrade: websocket"), std::string::npos);
  RequestHead up = get;
  up.target = "/../etc/passwd";
  EXPECT_EQ(RouteRequest(up, kSpoken).status, 400);
  RequestHead head = get;
  head.method = "HEAD";
  EXPECT_TRUE(RouteRequest(head, kSpoken).head_only);
}

TEST(Routing, StaticPathsCannotLeaveTheRoot) {
  EXPECT_EQ(SafeRelativePath("/"), "index.html");
  EXPECT_EQ(SafeRelativePath("/app.js"), "app.js");
  EXPECT_EQ(SafeRelativePath("/img/a.png"), "img/a.png");
  EXPECT_EQ(SafeRelativePath("/img/"), "img/index.html");
  for (const char* bad : {"", "app.js", "//etc/passwd", "/../etc/passwd", "/a/../../b", "/a/./b", "/..", "/%2e%2e/x", "/a\\b", "/a//b"}) {
    EXPECT_FALSE(SafeRelativePath(bad)) << bad;
  }
  EXPECT_EQ(ContentType("/x/index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(ContentType("app.js"), "application/javascript; charset=utf-8");
  EXPECT_EQ(ContentType("noext"), "application/octet-stream");
}

TEST(Routing, QueryValues) {
  EXPECT_EQ(QueryValue("a=1&token=xyz&b", "token"), "xyz");
  EXPECT_EQ(QueryValue("a=1&b", "b"), "");
  EXPECT_EQ(QueryValue("", "token"), "");
  EXPECT_EQ(QueryValue("tokenx=1", "token"), "");
}

}  // namespace
}  // namespace rotorlab::web
