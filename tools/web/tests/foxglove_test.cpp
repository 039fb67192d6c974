// The Foxglove WebSocket protocol's messages as rotorlab web writes and reads them. The protocol
// end to end, against the reference client of @foxglove/ws-protocol: tests/support/foxglove.sh.
#include "rotorlab/web/foxglove.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace rotorlab::web::foxglove {
namespace {

using nlohmann::json;

TEST(Foxglove, ServerMessages) {
  const json info = json::parse(ServerInfo("rotorlab web", true, {{"dds_domain", "3"}}, "s1"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["capabilities"], json::array({"clientPublish"}));
  EXPECT_EQ(info["supportedEncodings"], json::array({"json"}));
  EXPECT_EQ(info["metadata"]["dds_domain"], "3");
  EXPECT_EQ(json::parse(ServerInfo("x", false, {}, "s"))["capabilities"], json::array());

  const json adv = json::parse(Advertise({{7, "/trms/state", "rotorlab.State", StateSchema()}}));
  EXPECT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 1U);
  EXPECT_EQ(adv["channels"][0]["id"], 7);
  EXPECT_EQ(adv["channels"][0]["topic"], "/trms/state");
  EXPECT_EQ(adv["channels"][0]["encoding"], "json");
  EXPECT_EQ(adv["channels"][0]["schemaEncoding"], "jsonschema");
  const json schema = json::parse(adv["channels"][0]["schema"].get<std::string>());
  EXPECT_EQ(schema["type"], "object");
  for (const char* field : {"rig", "cycle", "t", "y", "r", "u", "controller"}) EXPECT_TRUE(schema["properties"].contains(field)) << field;
  for (const std::string* s : {&StatusSchema(), &EventSchema()}) EXPECT_EQ(json::parse(*s)["type"], "object");

  EXPECT_EQ(json::parse(Unadvertise({1, 2, 3}))["channelIds"], json::array({1, 2, 3}));
  const json st = json::parse(Status(Level::kError, "refused"));
  EXPECT_EQ(st["level"], 2);
  EXPECT_EQ(st["message"], "refused");
  EXPECT_TRUE(json::parse(Status(Level::kInfo, "bad utf-8 \xff")).is_object());
}

TEST(Foxglove, MessageDataIsLittleEndian) {
  const std::string m = MessageData(0x01020304U, 0x1122334455667788ULL, "{}");
  ASSERT_EQ(m.size(), 15U);
  EXPECT_EQ(m[0], 1);
  EXPECT_EQ(m.substr(1, 4), std::string("\x04\x03\x02\x01", 4));
  EXPECT_EQ(m.substr(5, 8), std::string("\x88\x77\x66\x55\x44\x33\x22\x11", 8));
  EXPECT_EQ(m.substr(13), "{}");
}

TEST(Foxglove, ParsesClientMessages) {
  ClientMessage m = ParseText(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":4},{"id":1,"channelId":5}]})");
  EXPECT_EQ(m.op, ClientMessage::Op::kSubscribe);
  EXPECT_EQ(m.subscriptions, (std::vector<std::pair<uint32_t, uint32_t>>{{0, 4}, {1, 5}}));
  m = ParseText(R"({"op":"unsubscribe","subscriptionIds":[1]})");
  EXPECT_EQ(m.op, ClientMessage::Op::kUnsubscribe);
  EXPECT_EQ(m.ids, std::vector<uint32_t>{1});
  m = ParseText(R"({"op":"advertise","channels":[{"id":1,"topic":"/trms/command","encoding":"json","schemaName":"cmd"}]})");
  ASSERT_EQ(m.channels.size(), 1U);
  EXPECT_EQ(m.channels[0].topic, "/trms/command");
  EXPECT_EQ(m.channels[0].encoding, "json");
  m = ParseText(R"({"op":"getParameters","parameterNames":[]})");
  EXPECT_EQ(m.op, ClientMessage::Op::kUnsupported);
  EXPECT_EQ(m.name, "getParameters");

  const std::string data("\x01\x02\x00\x00\x00{\"verb\":\"stop\"}", 20);
  m = ParseBinary(data);
  EXPECT_EQ(m.op, ClientMessage::Op::kMessageData);
  EXPECT_EQ(m.channel_id, 2U);
  EXPECT_EQ(m.payload, "{\"verb\":\"stop\"}");
  EXPECT_EQ(ParseBinary(std::string("\x02xyz", 4)).op, ClientMessage::Op::kUnsupported);
}

TEST(Foxglove, RefusesMalformedClientMessagesWithAReason) {
  for (const char* bad : {"", "[]", "{\"op\":1}", "{\"op\":\"subscribe\"}", "{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":-1,\"channelId\":1}]}",
                          "{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":4294967296,\"channelId\":1}]}", "{\"op\":\"advertise\",\"channels\":[{\"id\":1}]}",
                          "{\"op\":\"unadvertise\",\"channelIds\":[\"a\"]}"}) {
    EXPECT_THROW((void)ParseText(bad), std::invalid_argument) << bad;
  }
  EXPECT_THROW((void)ParseBinary(""), std::invalid_argument);
  EXPECT_THROW((void)ParseBinary(std::string("\x01\x02", 2)), std::invalid_argument);
}

}  // namespace
}  // namespace rotorlab::web::foxglove
