// The live page's HTTP shell on 127.0.0.1 (any free port): the page and Chart.js are served, the
// state as JSON, updates as Server-Sent Events; a client beyond the limit gets 503, a client that
// goes away is dropped, and stop() returns while a stream is open.
#include "services/monitor/live_server.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

namespace pam::services {
namespace {

namespace fs = std::filesystem;

LiveSettings settings(std::size_t max_clients) {
  LiveSettings s;
  s.samples = 100;
  s.points = 10;
  s.max_clients = max_clients;
  s.rate = 50;
  return s;
}

// Waits (at most 10 s) until `done` holds.
template <class F>
bool eventually(F done) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

class LiveServerTest : public ::testing::Test {
 protected:
  void start(std::size_t max_clients) {
    feed_ = std::make_unique<LiveFeed>(settings(max_clients));
    chartjs_ = fs::path(PAM_TEST_DATA_DIR) / "fake_chart.js";
    std::ofstream(chartjs_) << "window.Chart = function () {};\n";
    LiveServerOptions o;
    o.port = 0;
    o.chartjs_file = chartjs_.string();
    server_ = std::make_unique<LiveServer>(*feed_, o);
    server_->start();
    ASSERT_GT(server_->port(), 0);
  }
  httplib::Client client() const { return httplib::Client("127.0.0.1", server_->port()); }
  void TearDown() override {
    if (server_) server_->stop();
    fs::remove(chartjs_);
  }
  std::unique_ptr<LiveFeed> feed_;
  std::unique_ptr<LiveServer> server_;
  fs::path chartjs_;
};

TEST_F(LiveServerTest, ServesThePageChartJsAndTheState) {
  start(2);
  auto c = client();
  auto r = c.Get("/");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(r->body.find("<title>pam-ilc live</title>"), std::string::npos);
  r = c.Get("/live.js");
  ASSERT_TRUE(r);
  EXPECT_NE(r->body.find("new EventSource('/events')"), std::string::npos);
  r = c.Get("/js/chart.js");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->body, "window.Chart = function () {};\n");
  r = c.Get("/api/state");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  EXPECT_EQ(r->body, feed_->snapshot(0.0));  // no services yet, so no ages that differ
  EXPECT_EQ(c.Get("/nothing-here")->status, 404);
}

TEST_F(LiveServerTest, StreamsUpdatesAsServerSentEvents) {
  start(2);
  for (std::uint64_t k = 0; k < 50; ++k) {
    TelemetrySample s;
    s.iteration = 1;
    s.sample = k;
    feed_->add(s);
  }
  std::string received, type;
  bool added = false;
  auto c = client();
  auto r = c.Get(
      "/events",
      [&](const httplib::Response& res) {
        type = res.get_header_value("Content-Type");
        return true;
      },
      [&](const char* data, std::size_t n) {
        received.append(data, n);
        int messages = 0;  // complete ones: each is a JSON object and a blank line
        for (std::size_t at = received.find("}\n\n"); at != std::string::npos; at = received.find("}\n\n", at + 1))
          ++messages;
        if (messages == 1 && !added) {  // the next one should carry this row only
          TelemetrySample s;
          s.iteration = 1;
          s.sample = 50;
          feed_->add(s);
          added = true;
        }
        return messages < 2;
      });
  ASSERT_TRUE(added);
  EXPECT_EQ(type, "text/event-stream");
  EXPECT_EQ(received.rfind("retry: 1000\n\ndata: {\"meta\":", 0), 0u) << received.substr(0, 200);
  EXPECT_NE(received.find(R"("reset":true,"rows":{"sample":[0,10,20,30,40],)"), std::string::npos);
  EXPECT_NE(received.find(R"("reset":false,"rows":{"sample":[50],)"), std::string::npos) << received;
  EXPECT_TRUE(eventually([&] { return feed_->clients() == 0; })) << "the stream that went away still counts";
}

TEST_F(LiveServerTest, RefusesClientsBeyondTheLimitAndDropsThoseThatLeave) {
  start(1);
  std::atomic<bool> release{false};
  std::thread holder([&] {
    auto c = client();
    c.Get("/events", [&](const char*, std::size_t) { return !release.load(); });
  });
  ASSERT_TRUE(eventually([&] { return feed_->clients() == 1; }));
  auto c = client();
  auto r = c.Get("/events");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503);
  EXPECT_EQ(r->body, "too many live clients (at most 1; pam-monitor --http-clients)");
  release = true;
  holder.join();
  EXPECT_TRUE(eventually([&] { return feed_->clients() == 0; }));
  std::atomic<bool> got{false};
  std::thread again([&] {
    auto c2 = client();
    c2.Get("/events", [&](const char*, std::size_t) {
      got = true;
      return false;
    });
  });
  again.join();
  EXPECT_TRUE(got) << "a place is free again once the first client left";
}

TEST_F(LiveServerTest, StopReturnsWhileAStreamIsOpen) {
  start(2);
  std::thread reader([&] {
    auto c = client();
    c.Get("/events", [](const char*, std::size_t) { return true; });
  });
  ASSERT_TRUE(eventually([&] { return feed_->clients() == 1; }));
  server_->stop();
  reader.join();
  EXPECT_EQ(feed_->clients(), 0u);
}

TEST_F(LiveServerTest, APortInUseIsAClearError) {
  start(2);
  LiveServerOptions o;
  o.port = server_->port();
  LiveServer second(*feed_, o);
  try {
    second.start();
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "live page: cannot listen on 127.0.0.1:" + std::to_string(o.port) +
                                         " (in use? pam-monitor --http-port N, 0 = off)");
  }
}

}  // namespace
}  // namespace pam::services
