// The Foxglove WebSocket protocol as pam-foxglove speaks it (services/foxglove/foxglove_protocol.hpp):
// frames byte by byte, who may connect, the channels, a client's requests.
#include "services/foxglove/foxglove_protocol.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace pam::services::foxglove {
namespace {

using nlohmann::json;

TEST(FoxgloveProtocol, MessageFrameIsOpcodeSubscriptionTimeAndPayloadLittleEndian) {
  const std::uint8_t payload[] = {'a', 'b'};
  const std::string f = message_frame(0x01020304u, 0x1122334455667788ULL, payload, 2);
  const std::string want(
      "\x01\x04\x03\x02\x01\x88\x77\x66\x55\x44\x33\x22\x11"
      "ab",
      15);
  EXPECT_EQ(f, want);
  EXPECT_EQ(message_frame(0, 0, nullptr, 0), std::string(13, '\0').replace(0, 1, "\x01"));
}

TEST(FoxgloveProtocol, OnlyThisHostsPagesFoxglovesAppAndConfiguredOriginsMayConnect) {
  EXPECT_TRUE(origin_allowed("", {}));  // a program (ws, PlotJuggler), not a page
  EXPECT_TRUE(origin_allowed("http://127.0.0.1:8787", {}));
  EXPECT_TRUE(origin_allowed("http://localhost", {}));
  EXPECT_TRUE(origin_allowed("https://localhost:8443", {}));
  EXPECT_TRUE(origin_allowed("http://[::1]:8080", {}));
  EXPECT_TRUE(origin_allowed("https://app.foxglove.dev", {}));
  EXPECT_FALSE(origin_allowed("http://127.0.0.1.evil.example", {}));
  EXPECT_FALSE(origin_allowed("http://localhost:80x", {}));
  EXPECT_FALSE(origin_allowed("http://localhostx", {}));
  EXPECT_FALSE(origin_allowed("https://app.foxglove.dev.evil.example", {}));
  EXPECT_FALSE(origin_allowed("https://lab.example", {}));
  EXPECT_TRUE(origin_allowed("https://lab.example", {"https://lab.example"}));
  EXPECT_FALSE(origin_allowed("https://lab.example:1", {"https://lab.example"}));
}

TEST(FoxgloveProtocol, TheNewerSubprotocolIsChosenWhenBothAreOffered) {
  EXPECT_EQ(choose_subprotocol({"foxglove.websocket.v1", "foxglove.sdk.v1"}).value(), "foxglove.sdk.v1");
  EXPECT_EQ(choose_subprotocol({"chat", "foxglove.websocket.v1"}).value(), "foxglove.websocket.v1");
  EXPECT_FALSE(choose_subprotocol({}));
  EXPECT_FALSE(choose_subprotocol({"foxglove.websocket.v2"}));
}

TEST(FoxgloveProtocol, EveryDashboardTopicOfEveryRigIsAnOmgidlAndWhereItMapsARos2msgChannel) {
  const auto c = channels_for({"a", "b"});
  // 7 dashboard topics (deploy/security/access.conf), in two languages but the summary (its field J
  // is no ROS 2 name: omgidl only), two rigs; not the plant's three command topics.
  ASSERT_EQ(c.size(), 26u);
  for (std::size_t i = 0; i < c.size(); ++i) EXPECT_EQ(c[i].id, i + 1);
  EXPECT_EQ(c[0].topic, "pam/a/plant/state");
  EXPECT_EQ(c[0].schema_encoding, "omgidl");
  EXPECT_EQ(c[0].schema_name, "pam::msg::PlantState");
  EXPECT_NE(c[0].schema.find("struct PlantState"), std::string::npos);
  EXPECT_EQ(c[1].topic, "/pam/a/plant/state");
  EXPECT_EQ(c[1].schema_encoding, "ros2msg");
  EXPECT_EQ(c[1].schema_name, "pam/msg/PlantState");
  EXPECT_EQ(c[1].dds_topic(), "pam/a/plant/state");
  EXPECT_EQ(c[13].topic, "pam/b/plant/state");
  for (const auto& ch : c) {
    if (ch.what == "controller/metrics") {
      EXPECT_EQ(ch.schema_encoding, "omgidl");
    }
  }
  for (const auto& ch : c)
    for (const char* no : {"memory/request", "valve/command", "trial/command", "operator/command"})
      EXPECT_EQ(ch.topic.find(no), std::string::npos) << ch.topic;  // not a dashboard's
  const json adv = json::parse(advertise_json({c[0]}));
  EXPECT_EQ(adv["op"], "advertise");
  EXPECT_EQ(adv["channels"][0]["id"], 1);
  EXPECT_EQ(adv["channels"][0]["encoding"], "cdr");
  EXPECT_EQ(adv["channels"][0]["schema"], c[0].schema);
  const json info = json::parse(server_info_json("pam-foxglove", "s1", {{"rigs", "a,b"}}));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["sessionId"], "s1");
  EXPECT_EQ(info["metadata"]["rigs"], "a,b");
  EXPECT_TRUE(info["capabilities"].empty());  // no clientPublish, parameters or services
}

int level_of(const std::string& status) { return json::parse(status)["level"].get<int>(); }
std::string text_of(const std::string& status) { return json::parse(status)["message"].get<std::string>(); }

TEST(FoxgloveProtocol, SubscribeAndUnsubscribeAndWhatIsRefused) {
  Subscriptions s;
  const std::set<std::uint32_t> channels{1, 2, 3};
  EXPECT_TRUE(
      s.handle(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":2},{"id":8,"channelId":2}]})", channels)
          .empty());
  EXPECT_EQ(s.of(2), (std::vector<std::uint32_t>{7, 8}));
  EXPECT_TRUE(s.of(1).empty());
  auto r = s.handle(R"({"op":"subscribe","subscriptions":[{"id":9,"channelId":99},{"id":7,"channelId":1}]})", channels);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(level_of(r[0]), 2);
  EXPECT_NE(text_of(r[0]).find("no channel 99"), std::string::npos);
  EXPECT_NE(text_of(r[1]).find("7 is in use"), std::string::npos);
  EXPECT_EQ(s.size(), 2u);
  r = s.handle(R"({"op":"unsubscribe","subscriptionIds":[7,42]})", channels);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(level_of(r[0]), 1);
  EXPECT_EQ(s.of(2), (std::vector<std::uint32_t>{8}));
  EXPECT_EQ(s.channels(), (std::set<std::uint32_t>{2}));
  for (const char* bad :
       {"not json", "[1]", R"({"op":"subscribe"})", R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})",
        R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})"}) {
    SCOPED_TRACE(bad);
    r = s.handle(bad, channels);
    ASSERT_EQ(r.size(), 1u);
    EXPECT_EQ(level_of(r[0]), 2);
  }
  for (const char* op : {"advertise", "publish", "getParameters", "setParameters", "callService"}) {
    r = s.handle(std::string(R"({"op":")") + op + R"("})", channels);
    ASSERT_EQ(r.size(), 1u);
    EXPECT_NE(text_of(r[0]).find("read-only"), std::string::npos) << op;
  }
  EXPECT_EQ(s.size(), 1u);
}

}  // namespace
}  // namespace pam::services::foxglove
