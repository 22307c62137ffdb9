// The live page's HTTP shell on 127.0.0.1 (any free port): the page and Chart.js are served, the
// state as JSON, updates as Server-Sent Events; a new browser beyond the stream limit replaces the
// oldest stream, a client that goes away is dropped, and stop() returns while a stream is open.
// Bad clients (issue 11, item 4), each against the real server and bounded in time: a big body (413,
// read no further), the Host header (421/400), slow and idle connections, a full pool (503), idle
// event streams; the page keeps being served through each.
// (Over 15 KB: each HTTP limit is exercised against a real server; the clients share helpers here.)
#include "services/monitor/live_server.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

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

// A raw TCP connection to 127.0.0.1:port, for what httplib's client will not send.
class Raw {
 public:
  explicit Raw(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ok_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~Raw() { close(); }
  Raw(const Raw&) = delete;
  Raw& operator=(const Raw&) = delete;
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  bool ok() const { return ok_; }
  bool send(const std::string& s) {
    std::size_t done = 0;
    while (done < s.size()) {
      const ssize_t n = ::send(fd_, s.data() + done, s.size() - done, MSG_NOSIGNAL);
      if (n <= 0) return false;
      done += static_cast<std::size_t>(n);
    }
    return true;
  }
  // What arrives within `seconds`, until the peer closes or `until` is in it.
  std::string receive(double seconds, const std::string& until = "") {
    std::string got;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      char buf[4096];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) {
        closed_ = true;
        break;
      }
      got.append(buf, static_cast<std::size_t>(n));
      if (!until.empty() && got.find(until) != std::string::npos) break;
    }
    return got;
  }
  // True when the peer closed the connection (within `seconds`), data before it dropped.
  bool closed_by_peer(double seconds) {
    receive(seconds);
    return closed_;
  }

 private:
  int fd_ = -1;
  bool ok_ = false;
  bool closed_ = false;
};

// The status line's code of a raw response ("HTTP/1.1 413 ..." -> 413), 0 if none.
int status_of(const std::string& response) {
  if (response.rfind("HTTP/1.1 ", 0) != 0 || response.size() < 12) return 0;
  return std::stoi(response.substr(9, 3));
}

// This process's resident memory [bytes] (the server runs in it).
double rss_bytes() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) * 1024.0;
  return 0;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

class LiveServerTest : public ::testing::Test {
 protected:
  void start(std::size_t max_clients, LiveServerOptions o = {}) {
    feed_ = std::make_unique<LiveFeed>(settings(max_clients));
    chartjs_ = fs::path(PAM_TEST_DATA_DIR) / "fake_chart.js";
    std::ofstream(chartjs_) << "window.Chart = function () {};\n";
    o.port = 0;
    o.chartjs_file = chartjs_.string();
    server_ = std::make_unique<LiveServer>(*feed_, o);
    server_->start();
    ASSERT_GT(server_->port(), 0);
  }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_connection_timeout(2);
    c.set_read_timeout(5);
    return c;
  }
  std::string host() const { return "127.0.0.1:" + std::to_string(server_->port()); }
  // A GET / by the page's client answers 200, within `seconds`.
  bool page_served_within(double seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    auto c = client();
    auto r = c.Get("/");
    return r && r->status == 200 && seconds_since(t0) < seconds;
  }
  // A raw request's whole answer (within 3 s).
  std::string raw_request(const std::string& request) {
    Raw r(server_->port());
    EXPECT_TRUE(r.ok());
    r.send(request);
    return r.receive(3.0);
  }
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
  EXPECT_NE(r->body.find("new EventSource('events')"),
            std::string::npos);  // relative: the page works under /rig/<rig>/ too
  r = c.Get("/js/chart.js");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->body, "window.Chart = function () {};\n");
  r = c.Get("/api/state");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  EXPECT_EQ(r->body, feed_->snapshot(0.0));  // no services yet, so no ages that differ
  EXPECT_EQ(c.Get("/nothing-here")->status, 404);
}

// pam-monitor --rigs a,b: every rig's page also at /rig/<rig>/ (a redirect without the last '/'), and
// the first rig's / an index linking each rig's page at its own port, on the host the browser used.
TEST_F(LiveServerTest, SeveralRigsHaveAnIndexAndEachPageUnderRigName) {
  LiveServerOptions o;
  o.rig = "bench_a";
  o.rigs_index = true;
  start(2, o);
  auto c = client();
  auto r = c.Get("/");
  ASSERT_TRUE(r);
  EXPECT_NE(r->body.find("no rig's page listens yet"), std::string::npos);
  server_->set_rigs({{"bench_a", server_->port()}, {"bench_b", 9123}});
  r = c.Get("/");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(r->body.find("href=\"http://127.0.0.1:" + std::to_string(server_->port()) + "/rig/bench_a/\""),
            std::string::npos)
      << r->body;
  EXPECT_NE(r->body.find("href=\"http://127.0.0.1:9123/rig/bench_b/\""), std::string::npos) << r->body;
  EXPECT_EQ(r->body.find("<title>pam-ilc live</title>"), std::string::npos);  // the index, not a page
  httplib::Client local("localhost", server_->port());
  r = local.Get("/");
  ASSERT_TRUE(r);
  EXPECT_NE(r->body.find("href=\"http://localhost:9123/rig/bench_b/\""), std::string::npos) << r->body;
  r = c.Get("/rig/bench_a/");
  ASSERT_TRUE(r);
  EXPECT_NE(r->body.find("<title>pam-ilc live</title>"), std::string::npos);
  for (const char* path : {"/rig/bench_a/live.js", "/rig/bench_a/live.css", "/rig/bench_a/js/chart.js"}) {
    r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 200) << path;
  }
  r = c.Get("/rig/bench_a/api/state");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->body, feed_->snapshot(0.0));
  EXPECT_EQ(c.Get("/api/state")->body, feed_->snapshot(0.0));  // the rig's state stays at / of its port
  r = c.Get("/rig/bench_a");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 301);
  EXPECT_EQ(r->get_header_value("Location"), "/rig/bench_a/");
  EXPECT_EQ(c.Get("/rig/bench_b/")->status, 404);  // another rig's page is on its own port
}

// The fuzz harness's way in (tests/fuzz/http_request_fuzz.cpp): one connection on a socketpair,
// served with the same routes and checks, nothing bound.
TEST(LiveServerConnection, AConnectionOnASocketpairIsServedWithTheSameChecks) {
  LiveFeed feed(settings(2));
  LiveServerOptions o;
  o.port = 8787;
  o.chartjs_file = "/nonexistent/chart.js";
  LiveServer server(feed, o);
  auto exchange = [&](const std::string& request) {
    int sv[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
    EXPECT_EQ(::send(sv[0], request.data(), request.size(), MSG_NOSIGNAL), static_cast<ssize_t>(request.size()));
    std::thread t([&] { server.serve_connection(sv[1]); });
    std::string got;
    char buf[4096];
    for (ssize_t n; (n = ::recv(sv[0], buf, sizeof buf, 0)) > 0;) got.append(buf, static_cast<std::size_t>(n));
    ::close(sv[0]);
    t.join();
    return got;
  };
  // (Connection: close: the server ends the connection after its answer. A client that half-closes
  // is taken for gone, as httplib's own stream does.)
  const std::string page = exchange("GET / HTTP/1.1\r\nHost: 127.0.0.1:8787\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(status_of(page), 200) << page.substr(0, 200);
  EXPECT_NE(page.find("<title>pam-ilc live</title>"), std::string::npos);
  EXPECT_EQ(status_of(exchange("GET / HTTP/1.1\r\nHost: evil.example\r\n\r\n")), 421);
  EXPECT_EQ(status_of(exchange("DELETE / HTTP/1.1\r\nHost: 127.0.0.1:8787\r\nConnection: close\r\n\r\n")), 405);
}

// Issue 26: every answer, a refusal too, says no sniffing, no framing, this origin only.
TEST_F(LiveServerTest, EveryAnswerCarriesTheSecurityHeaders) {
  start(2);
  auto c = client();
  for (const char* path : {"/", "/live.js", "/api/state", "/nothing-here"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->get_header_value("X-Content-Type-Options"), "nosniff") << path;
    EXPECT_EQ(r->get_header_value("X-Frame-Options"), "DENY") << path;
    const std::string csp = r->get_header_value("Content-Security-Policy");
    EXPECT_NE(csp.find("frame-ancestors 'none'"), std::string::npos) << path << ": " << csp;
    EXPECT_NE(csp.find("script-src 'self'"), std::string::npos) << path << ": " << csp;
    EXPECT_EQ(csp.find("unsafe-inline"), std::string::npos) << path << ": " << csp;
  }
  const std::string refused = raw_request("GET / HTTP/1.1\r\nHost: evil.example\r\n\r\n");
  EXPECT_NE(refused.find("421"), std::string::npos) << refused;
  EXPECT_NE(refused.find("X-Content-Type-Options: nosniff"), std::string::npos) << refused;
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

TEST_F(LiveServerTest, ANewBrowserReplacesTheOldestStreamAndAPlaceFreesWhenOneLeaves) {
  start(2);
  // Two streams hold both places; the first opened is the oldest.
  std::atomic<bool> release{false};
  std::string first_got;
  std::atomic<bool> first_done{false};
  std::thread first([&] {
    auto c = client();
    c.Get("/events", [&](const char* d, std::size_t n) {
      first_got.append(d, n);
      return !release.load();
    });
    first_done = true;
  });
  ASSERT_TRUE(eventually([&] { return feed_->clients() == 1; }));
  std::thread second([&] {
    auto c = client();
    c.Get("/events", [&](const char*, std::size_t) { return !release.load(); });
  });
  ASSERT_TRUE(eventually([&] { return feed_->clients() == 2; }));
  // A third browser gets a stream: the oldest is told to wait 30 s and closed by the server.
  std::atomic<bool> got{false};
  std::thread third([&] {
    auto c = client();
    c.Get("/events", [&](const char*, std::size_t) {
      got = true;
      return false;
    });
  });
  third.join();
  EXPECT_TRUE(got) << "the new browser got no stream";
  EXPECT_TRUE(eventually([&] { return first_done.load(); })) << "the oldest stream was not closed";
  first.join();
  EXPECT_NE(first_got.find("retry: 30000\nevent: replaced\ndata: a newer browser took this place (at most 2 live "
                           "pages at once; pam-monitor --http-clients)\n\n"),
            std::string::npos)
      << first_got;
  EXPECT_EQ(server_->streams_replaced(), 1u);
  release = true;
  second.join();
  EXPECT_TRUE(eventually([&] { return feed_->clients() == 0; })) << "the streams that went away still count";
  std::atomic<bool> again{false};
  std::thread fourth([&] {
    auto c = client();
    c.Get("/events", [&](const char*, std::size_t) {
      again = true;
      return false;
    });
  });
  fourth.join();
  EXPECT_TRUE(again) << "a place is free again once the clients left";
  EXPECT_EQ(server_->streams_replaced(), 1u) << "a free place replaces nobody";
}

TEST_F(LiveServerTest, FourIdleStreamsDoNotLockOutTheNextBrowser) {
  start(4);
  // Four clients that ask for the stream and never read a byte of it.
  std::vector<std::unique_ptr<Raw>> idle;
  for (int i = 0; i < 4; ++i) {
    idle.push_back(std::make_unique<Raw>(server_->port()));
    ASSERT_TRUE(idle.back()->send("GET /events HTTP/1.1\r\nHost: " + host() + "\r\n\r\n"));
  }
  ASSERT_TRUE(eventually([&] { return feed_->clients() == 4; }));
  for (int k = 0; k < 3; ++k) {  // three more browsers in turn: each gets its stream at once
    const auto t0 = std::chrono::steady_clock::now();
    std::atomic<bool> got{false};
    auto c = client();
    c.Get("/events", [&](const char*, std::size_t) {
      got = true;
      return false;
    });
    EXPECT_TRUE(got) << "browser " << k;
    EXPECT_LT(seconds_since(t0), 1.5) << "browser " << k;
  }
  EXPECT_EQ(server_->streams_replaced(), 3u);
  EXPECT_TRUE(page_served_within(1.0));
}

TEST_F(LiveServerTest, ABigBodyIsRefusedWith413BeforeItIsRead) {
  start(2);
  // 300 MB announced, the first 64 MB of it sent while the answer is awaited: 413 at once,
  // and the server does not hold the body (it read at most 4 MB of it, and dropped that).
  const double rss0 = rss_bytes();
  Raw r(server_->port());
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE(r.send("POST / HTTP/1.1\r\nHost: " + host() + "\r\nContent-Length: 300000000\r\n\r\n"));
  std::atomic<std::size_t> sent{0};
  std::thread body([&] {
    const std::string mb(1 << 20, 'x');
    for (int i = 0; i < 64 && r.send(mb); ++i) sent += mb.size();
  });
  const std::string answer = r.receive(3.0, "\r\n\r\n");
  body.join();
  EXPECT_EQ(status_of(answer), 413) << answer;
  EXPECT_NE(answer.find("Connection: close"), std::string::npos) << answer;
  EXPECT_LT(rss_bytes() - rss0, 32.0 * 1024 * 1024) << "sent " << sent.load();
  r.close();
  // A body of unknown length, one above the limit on a GET, and a small POST (not a method of the page).
  EXPECT_EQ(status_of(raw_request("POST /api/state HTTP/1.1\r\nHost: " + host() +
                                  "\r\nTransfer-Encoding: chunked\r\n\r\n100000\r\n")),
            413);
  EXPECT_EQ(status_of(raw_request("GET / HTTP/1.1\r\nHost: " + host() + "\r\nContent-Length: 5000\r\n\r\n")), 413);
  const std::string post = raw_request("POST / HTTP/1.1\r\nHost: " + host() + "\r\nContent-Length: 2\r\n\r\n{}");
  EXPECT_EQ(status_of(post), 405) << post;
  EXPECT_NE(post.find("Allow: GET, HEAD"), std::string::npos) << post;
  EXPECT_EQ(status_of(raw_request("GET / HTTP/1.1\r\nHost: " + host() + "\r\nContent-Length: x1\r\n\r\n")), 400);
  // The page's client, as ever.
  auto c = client();
  auto res = c.Post("/", std::string(100000, 'y'), "text/plain");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 413);
  EXPECT_TRUE(page_served_within(1.0));
}

TEST_F(LiveServerTest, TheHostMustBeThisServerOnLoopback) {
  start(2);
  const std::string p = std::to_string(server_->port());
  const auto get = [&](const std::string& headers) {
    return status_of(raw_request("GET /api/state HTTP/1.1\r\nConnection: close\r\n" + headers + "\r\n"));
  };
  EXPECT_EQ(get("Host: 127.0.0.1:" + p + "\r\n"), 200);
  EXPECT_EQ(get("Host: localhost:" + p + "\r\n"), 200);
  EXPECT_EQ(get("Host: LocalHost:" + p + "\r\n"), 200);  // names are not case-sensitive
  for (const std::string& h :
       std::vector<std::string>{"evil.example", "evil.example:" + p, "127.0.0.1", "localhost", "127.0.0.1:1" + p,
                                "127.0.0.1:" + p + ".evil.example", "localhost.:" + p, "127.0.0.2:" + p, "[::1]:" + p})
    EXPECT_EQ(get("Host: " + h + "\r\n"), 421) << h;
  EXPECT_EQ(get(""), 400) << "no Host";
  EXPECT_EQ(get("Host: 127.0.0.1:" + p + "\r\nHost: evil.example\r\n"), 400) << "two Hosts";
  const std::string body = raw_request("GET / HTTP/1.1\r\nHost: evil.example\r\n\r\n");
  EXPECT_NE(body.find("this server answers to http://127.0.0.1:" + p + "/ and http://localhost:" + p + "/ only"),
            std::string::npos)
      << body;
  EXPECT_TRUE(page_served_within(1.0));
}

TEST_F(LiveServerTest, SlowAndIdleConnectionsDoNotBlockThePage) {
  start(4);
  // 12 clients that never send a byte and 12 that send their request one byte every 0.2 s.
  std::vector<std::unique_ptr<Raw>> idle, slow;
  for (int i = 0; i < 12; ++i) {
    idle.push_back(std::make_unique<Raw>(server_->port()));
    slow.push_back(std::make_unique<Raw>(server_->port()));
    ASSERT_TRUE(idle.back()->ok() && slow.back()->ok());
  }
  std::atomic<bool> done{false};
  std::thread trickle([&] {
    const std::string request = "GET / HTTP/1.1\r\nHost: " + host() + "\r\nX-Padding: " + std::string(200, 'p');
    for (std::size_t i = 0; i < request.size() && !done; ++i) {
      for (auto& s : slow) s->send(request.substr(i, 1));
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  for (int k = 0; k < 10; ++k) EXPECT_TRUE(page_served_within(1.0)) << "request " << k;
  // Each slow client is cut off by the server: its request did not arrive within read_timeout (2 s)
  // after its first byte; the idle ones after the keep-alive second.
  const auto t0 = std::chrono::steady_clock::now();
  for (auto& s : slow) EXPECT_TRUE(s->closed_by_peer(4.0));
  for (auto& s : idle) EXPECT_TRUE(s->closed_by_peer(1.0));
  EXPECT_LT(seconds_since(t0), 4.5);
  done = true;
  trickle.join();
  EXPECT_TRUE(page_served_within(1.0));
}

TEST_F(LiveServerTest, ConnectionsBeyondThePoolAndItsQueueGet503AndThePageComesBack) {
  LiveServerOptions o;
  o.workers = 2;
  o.max_queued = 3;
  start(1, o);  // 3 threads, 3 waiting: the 7th connection onwards is refused at once
  std::vector<std::unique_ptr<Raw>> idle;
  for (int i = 0; i < 12; ++i) {  // one by one (httplib listens with a backlog of 5)
    idle.push_back(std::make_unique<Raw>(server_->port()));
    ASSERT_TRUE(idle.back()->ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  int busy = 0;
  for (auto& c : idle) {
    const std::string a = c->receive(0.05, "\r\n\r\n");
    if (status_of(a) == 503) {
      ++busy;
      EXPECT_NE(a.find("Retry-After: 1"), std::string::npos) << a;
    }
  }
  EXPECT_GE(busy, 5) << "connections beyond 3 threads and 3 waiting places";
  EXPECT_GE(server_->connections_refused(), 5u);
  // The idle ones are closed after the keep-alive second: the page is served again.
  idle.clear();
  EXPECT_TRUE(eventually([&] { return page_served_within(1.0); }));
}

TEST_F(LiveServerTest, AnEndlessRequestLineOrHeaderIsCutOff) {
  start(2);
  const double rss0 = rss_bytes();
  {
    Raw r(server_->port());
    r.send("GET /" + std::string(1 << 20, 'a'));  // 1 MB and no end of line
    EXPECT_TRUE(r.closed_by_peer(3.0));
  }
  {
    Raw r(server_->port());
    std::string headers = "GET / HTTP/1.1\r\nHost: " + host() + "\r\n";
    for (int i = 0; i < 20000; ++i) headers += "X-" + std::to_string(i) + ": y\r\n";
    r.send(headers);
    EXPECT_TRUE(r.closed_by_peer(3.0));
  }
  EXPECT_LT(rss_bytes() - rss0, 16.0 * 1024 * 1024);
  EXPECT_TRUE(page_served_within(1.0));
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
