// pam-foxglove's WebSocket server (services/foxglove/foxglove_server.hpp) with a websocketpp client
// on 127.0.0.1: what a client gets on connection, a subscription's frames, who is refused, and the
// per-client send bound. No DDS.
#include "services/foxglove/foxglove_server.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace pam::services::foxglove {
namespace {

using nlohmann::json;
using WsClient = websocketpp::client<websocketpp::config::asio_client>;

// One client connection on a thread of its own; what it received, in order.
class Client {
 public:
  Client(int port, const std::vector<std::string>& subprotocols, const std::string& origin = "") {
    c_.clear_access_channels(websocketpp::log::alevel::all);
    c_.clear_error_channels(websocketpp::log::elevel::all);
    c_.init_asio();
    c_.set_open_handler([this](websocketpp::connection_hdl h) { set([&] { hdl_ = h, open_ = true; }); });
    c_.set_fail_handler([this](websocketpp::connection_hdl h) {
      const int code = static_cast<int>(c_.get_con_from_hdl(h)->get_response_code());
      set([&] { failed_ = code; });
    });
    c_.set_close_handler([this](websocketpp::connection_hdl) { set([&] { closed_ = true; }); });
    c_.set_message_handler([this](websocketpp::connection_hdl, WsClient::message_ptr m) {
      set([&] { got_.push_back({m->get_opcode() == websocketpp::frame::opcode::binary, m->get_payload()}); });
    });
    websocketpp::lib::error_code ec;
    auto con = c_.get_connection("ws://127.0.0.1:" + std::to_string(port), ec);
    if (ec) throw std::runtime_error(ec.message());
    for (const auto& p : subprotocols) con->add_subprotocol(p);
    if (!origin.empty()) con->replace_header("Origin", origin);
    c_.connect(con);
    thread_ = std::thread([this] { c_.run(); });
  }
  ~Client() {
    c_.stop();
    thread_.join();
  }
  // Waits (3 s at most) until `done` holds of what came.
  bool wait(const std::function<bool()>& done) {
    std::unique_lock<std::mutex> l(m_);
    return cv_.wait_for(l, std::chrono::seconds(3), done);
  }
  bool wait_messages(std::size_t n) {
    return wait([&] { return got_.size() >= n; });
  }
  void send(const std::string& text) {
    websocketpp::lib::error_code ec;
    c_.send(hdl_, text, websocketpp::frame::opcode::text, ec);
    ASSERT_FALSE(ec) << ec.message();
  }
  std::pair<bool, std::string> message(std::size_t i) {
    std::lock_guard<std::mutex> l(m_);
    return got_.at(i);
  }
  std::size_t count() {
    std::lock_guard<std::mutex> l(m_);
    return got_.size();
  }
  bool open_ = false, closed_ = false;
  int failed_ = 0;  // the HTTP status of a refused handshake

 private:
  template <typename F>
  void set(F f) {
    {
      std::lock_guard<std::mutex> l(m_);
      f();
    }
    cv_.notify_all();
  }
  WsClient c_;
  std::thread thread_;
  std::mutex m_;
  std::condition_variable cv_;
  websocketpp::connection_hdl hdl_;
  std::vector<std::pair<bool, std::string>> got_;  // (binary, payload)
};

std::vector<Channel> two_channels() {
  Channel a;
  a.id = 1;
  a.topic = "pam/r/plant/state";
  a.schema_name = "pam::msg::PlantState";
  a.schema = "struct PlantState { double t; };";
  a.schema_encoding = "omgidl";
  Channel b = a;
  b.id = 2;
  b.topic = "/pam/r/plant/state";
  b.schema_name = "pam/msg/PlantState";
  b.schema = "float64 t\n";
  b.schema_encoding = "ros2msg";
  return {a, b};
}

Server make_server(ServerOptions o = {}) {
  o.port = 0;
  o.session_id = "s1";
  return Server(two_channels(), o);
}

bool wait_until(const std::function<bool()>& f) {
  for (int i = 0; i < 300; ++i) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(FoxgloveServer, ServerInfoAdvertiseThenTheFramesOfASubscription) {
  ServerOptions o;
  o.port = 0;
  o.session_id = "s1";
  o.metadata = {{"rigs", "r"}};
  Server server(two_channels(), o);
  server.start();
  ASSERT_GT(server.port(), 0);
  Client c(server.port(), {"foxglove.websocket.v1"});
  ASSERT_TRUE(c.wait_messages(2));
  const json info = json::parse(c.message(0).second);
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["sessionId"], "s1");
  EXPECT_EQ(info["metadata"]["rigs"], "r");
  const json adv = json::parse(c.message(1).second);
  EXPECT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 2u);
  EXPECT_EQ(adv["channels"][1]["schemaEncoding"], "ros2msg");
  EXPECT_TRUE(server.wanted().empty());

  c.send(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":2}]})");
  ASSERT_TRUE(wait_until([&] { return server.wanted() == std::set<std::uint32_t>{2}; }));
  const std::uint8_t xyz[] = {'x', 'y', 'z'};
  server.publish(1, 5, xyz, 3);  // nobody subscribes to channel 1: not sent
  server.publish(2, 0x0102030405060708ULL, xyz, 3);
  ASSERT_TRUE(c.wait_messages(3));
  const auto [binary, frame] = c.message(2);
  EXPECT_TRUE(binary);
  EXPECT_EQ(frame, message_frame(7, 0x0102030405060708ULL, xyz, 3));
  EXPECT_EQ(server.stats().sent, 1u);

  c.send(R"({"op":"subscribe","subscriptions":[{"id":8,"channelId":5}]})");  // no channel 5
  ASSERT_TRUE(c.wait_messages(4));
  const json err = json::parse(c.message(3).second);
  EXPECT_EQ(err["op"], "status");
  EXPECT_EQ(err["level"], 2);

  server.new_session("s2");  // a new run: a new serverInfo
  ASSERT_TRUE(c.wait_messages(5));
  EXPECT_EQ(json::parse(c.message(4).second)["sessionId"], "s2");

  c.send(R"({"op":"unsubscribe","subscriptionIds":[7]})");
  ASSERT_TRUE(wait_until([&] { return server.wanted().empty(); }));
  server.publish(2, 6, xyz, 3);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(c.count(), 5u);
  server.stop();
  EXPECT_TRUE(c.wait([&] { return c.closed_; }));  // told it goes away
}

TEST(FoxgloveServer, APageOfAnotherOriginNoSubprotocolAndOneClientTooManyAreRefused) {
  ServerOptions o;
  o.max_clients = 1;
  Server server = make_server(o);
  server.start();
  {
    Client page(server.port(), {"foxglove.websocket.v1"}, "https://evil.example");
    ASSERT_TRUE(page.wait([&] { return page.failed_ != 0; }));
    EXPECT_EQ(page.failed_, 403);
  }
  {
    Client none(server.port(), {"chat.v1"});
    ASSERT_TRUE(none.wait([&] { return none.failed_ != 0; }));
    EXPECT_EQ(none.failed_, 400);
  }
  Client first(server.port(), {"foxglove.sdk.v1"}, "http://localhost:8787");
  ASSERT_TRUE(first.wait_messages(2));
  Client second(server.port(), {"foxglove.websocket.v1"});
  ASSERT_TRUE(second.wait([&] { return second.failed_ != 0; }));
  EXPECT_EQ(second.failed_, 503);
  EXPECT_EQ(server.stats().refused, 3u);
  EXPECT_EQ(server.stats().clients, 1u);
}

TEST(FoxgloveServer, AFrameThatWouldOverfillAClientsQueueIsDroppedNotQueued) {
  ServerOptions o;
  o.queue_bytes = 64;  // a frame of 13 + 100 bytes never fits
  Server server = make_server(o);
  server.start();
  Client c(server.port(), {"foxglove.websocket.v1"});
  ASSERT_TRUE(c.wait_messages(2));
  c.send(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  ASSERT_TRUE(wait_until([&] { return !server.wanted().empty(); }));
  const std::vector<std::uint8_t> big(100, 7), small(10, 7);
  server.publish(1, 1, big.data(), big.size());
  server.publish(1, 2, big.data(), big.size());
  EXPECT_EQ(server.stats().dropped, 2u);
  const auto drops = server.take_drops();
  ASSERT_EQ(drops.size(), 1u);
  EXPECT_EQ(drops[0].second, 2u);
  EXPECT_EQ(drops[0].first.rfind("127.0.0.1:", 0), 0u) << drops[0].first;
  EXPECT_TRUE(server.take_drops().empty());          // said once
  server.publish(1, 3, small.data(), small.size());  // 23 bytes fit
  ASSERT_TRUE(c.wait_messages(3));
  EXPECT_EQ(c.message(2).second, message_frame(1, 3, small.data(), small.size()));
  EXPECT_EQ(server.stats().sent, 1u);
}

TEST(FoxgloveServer, APortInUseIsSaidWithTheAddress) {
  Server first = make_server();
  ServerOptions o;
  o.port = first.port();
  try {
    Server second(two_channels(), o);
    FAIL() << "two servers on one port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(first.port())), std::string::npos) << e.what();
  }
  o.address = "not-an-address";
  EXPECT_THROW(Server(two_channels(), o), std::runtime_error);
}

}  // namespace
}  // namespace pam::services::foxglove
