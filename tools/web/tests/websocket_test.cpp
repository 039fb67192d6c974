// RFC 6455 handshake and framing, and the static file path guard of `rotorlab web`.
#include "rotorlab/web/websocket.hpp"

#include <gtest/gtest.h>

namespace rotorlab::web {
namespace {

// A client frame as a browser sends it: masked with the given key.
std::string ClientFrame(uint8_t first_byte, std::string_view payload, std::string_view mask = "\x37\xfa\x21\x3d") {
  std::string out;
  out.push_back(static_cast<char>(first_byte));
  const size_t n = payload.size();
  if (n < 126) {
    out.push_back(static_cast<char>(0x80 | n));
  } else if (n <= 0xFFFF) {
    out.push_back(static_cast<char>(0x80 | 126));
    out.push_back(static_cast<char>(n >> 8));
    out.push_back(static_cast<char>(n & 0xFF));
  } else {
    out.push_back(static_cast<char>(0x80 | 127));
    for (int shift = 56; shift >= 0; shift -= 8) out.push_back(static_cast<char>((static_cast<uint64_t>(n) >> shift) & 0xFF));
  }
  out.append(mask);
  for (size_t i = 0; i < n; ++i) out.push_back(static_cast<char>(payload[i] ^ mask[i % 4]));
  return out;
}

TEST(WebSocket, AcceptKeyOfTheRfcExample) {
  // RFC 6455 §1.3.
  EXPECT_EQ(AcceptKey("dGhlIHNhbXBsZSBub25jZQ=="), "s3pPLMBiTxaQ9kYGzzhZRbK+xOo=");
}

TEST(WebSocket, ParsesAnUpgradeRequest) {
  const auto r = ParseRequestHead(
      "GET /ws?rig=trms HTTP/1.1\r\nHost: localhost:8080\r\nUpgrade: websocket\r\nConnection: keep-alive, Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->method, "GET");
  EXPECT_EQ(r->path, "/ws");
  EXPECT_EQ(r->target, "/ws?rig=trms");
  EXPECT_EQ(r->headers.at("sec-websocket-key"), "dGhlIHNhbXBsZSBub25jZQ==");
  std::string why;
  EXPECT_TRUE(IsUpgrade(*r, &why)) << why;
}

TEST(WebSocket, RefusesIncompleteUpgradesWithAReason) {
  auto r = ParseRequestHead("GET /ws HTTP/1.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 8\r\nSec-WebSocket-Key: x\r\n\r\n");
  ASSERT_TRUE(r);
  std::string why;
  EXPECT_FALSE(IsUpgrade(*r, &why));
  EXPECT_NE(why.find("version 13"), std::string::npos);
  r = ParseRequestHead("GET /ws HTTP/1.1\r\nConnection: Upgrade\r\n\r\n");
  EXPECT_FALSE(IsUpgrade(*r, &why));
  EXPECT_NE(why.find("Upgrade: websocket"), std::string::npos);
  EXPECT_FALSE(ParseRequestHead("GARBAGE\r\n\r\n"));
  EXPECT_FALSE(ParseRequestHead("GET noslash HTTP/1.1\r\n\r\n"));
  EXPECT_FALSE(ParseRequestHead("GET / HTTP/1.1\r\nno colon here\r\n\r\n"));
}

TEST(WebSocket, ServerFramesUseTheThreeLengthForms) {
  for (const size_t n : {0UL, 5UL, 125UL, 126UL, 65535UL, 65536UL, 200000UL}) {
    const std::string payload(n, 'x');
    const std::string f = EncodeFrame(Opcode::kText, payload);
    EXPECT_EQ(static_cast<uint8_t>(f[0]), 0x81);
    const size_t header = n < 126 ? 2 : n <= 0xFFFF ? 4 : 10;
    ASSERT_EQ(f.size(), header + n) << n;
    EXPECT_EQ(static_cast<uint8_t>(f[1]) & 0x80, 0) << "server frames are unmasked";
    EXPECT_EQ(static_cast<uint8_t>(f[1]) & 0x7F, n < 126 ? n : n <= 0xFFFF ? 126 : 127);
  }
}

TEST(WebSocket, DecodesMaskedClientFramesOfEveryLengthForm) {
  for (const size_t n : {0UL, 3UL, 125UL, 126UL, 1000UL, 70000UL}) {
    std::string payload(n, '\0');
    for (size_t i = 0; i < n; ++i) payload[i] = static_cast<char>('a' + i % 26);
    const std::string wire = ClientFrame(0x81, payload) + "trailing";
    Frame f;
    size_t used = 0;
    std::string why;
    ASSERT_EQ(DecodeFrame(wire, 1 << 20, &f, &used, &why), DecodeStatus::kFrame) << why;
    EXPECT_EQ(f.payload, payload);
    EXPECT_EQ(f.opcode, Opcode::kText);
    EXPECT_TRUE(f.fin);
    EXPECT_EQ(wire.substr(used), "trailing");
    // Every proper prefix is incomplete, never an error or a frame.
    for (size_t cut : {size_t{0}, size_t{1}, used / 2, used - 1}) {
      EXPECT_EQ(DecodeFrame(std::string_view(wire).substr(0, cut), 1 << 20, &f, &used, &why), DecodeStatus::kIncomplete) << n << " cut " << cut;
    }
  }
}

TEST(WebSocket, RefusesWhatTheRfcForbids) {
  Frame f;
  size_t used = 0;
  std::string why;
  std::string unmasked = EncodeFrame(Opcode::kText, "hi");  // a server frame sent by a client
  EXPECT_EQ(DecodeFrame(unmasked, 1024, &f, &used, &why), DecodeStatus::kProtocolError);
  EXPECT_NE(why.find("masked"), std::string::npos);
  EXPECT_EQ(DecodeFrame(ClientFrame(0x09, "ping"), 1024, &f, &used, &why), DecodeStatus::kProtocolError) << "a fragmented ping";
  EXPECT_EQ(DecodeFrame(ClientFrame(0x89, std::string(126, 'p')), 1024, &f, &used, &why), DecodeStatus::kProtocolError) << "a long ping";
  EXPECT_EQ(DecodeFrame(ClientFrame(0xC1, "x"), 1024, &f, &used, &why), DecodeStatus::kProtocolError) << "RSV1 without an extension";
  EXPECT_EQ(DecodeFrame(ClientFrame(0x83, "x"), 1024, &f, &used, &why), DecodeStatus::kProtocolError) << "reserved opcode";
  EXPECT_EQ(DecodeFrame(ClientFrame(0x81, std::string(2000, 'x')), 1024, &f, &used, &why), DecodeStatus::kProtocolError) << "over the limit";
  EXPECT_NE(why.find("limit"), std::string::npos);
  ASSERT_EQ(DecodeFrame(ClientFrame(0x88, "\x03\xe8"), 1024, &f, &used, &why), DecodeStatus::kFrame);
  EXPECT_EQ(f.opcode, Opcode::kClose);
}

TEST(WebSocket, StaticPathsCannotLeaveTheRoot) {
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

}  // namespace
}  // namespace rotorlab::web
