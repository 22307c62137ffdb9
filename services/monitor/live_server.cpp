#include "services/monitor/live_server.hpp"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <sys/socket.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "services/monitor/web_assets.hpp"
#include "util/clock.hpp"

namespace pam::services {

namespace {

double seconds_now() { return util::monotonic_seconds(); }

constexpr double kKeepAliveEvery = 5.0;  // [s] an SSE comment when nothing is new, so a dead client is noticed

}  // namespace

LiveServer::LiveServer(LiveFeed& feed, LiveServerOptions o) : feed_(feed), o_(std::move(o)) {
  if (!(feed_.settings().rate > 0)) throw std::invalid_argument("live page: the update rate must be positive");
  std::ifstream in(o_.chartjs_file, std::ios::binary);
  if (in) {
    std::ostringstream all;
    all << in.rdbuf();
    chartjs_ = all.str();
  }
  if (chartjs_.empty())
    spdlog::warn("live page: cannot read Chart.js from '{}' (Debian package libjs-chart.js); the page will say so",
                 o_.chartjs_file);
}

LiveServer::~LiveServer() { stop(); }

void LiveServer::routes() {
  httplib::Server& s = *server_;
  for (const WebAsset& a : web_assets()) {
    const auto serve = [a](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-cache");
      res.set_content(a.body.data(), a.body.size(), std::string(a.content_type).c_str());
    };
    s.Get(std::string(a.path), serve);
    if (a.path == "/index.html") s.Get("/", serve);
  }
  s.Get("/js/chart.js", [this](const httplib::Request&, httplib::Response& res) {
    if (chartjs_.empty()) {
      res.status = 404;
      res.set_content("Chart.js not found at " + o_.chartjs_file + " (install libjs-chart.js)", "text/plain");
      return;
    }
    res.set_header("Cache-Control", "max-age=3600");
    res.set_content(chartjs_.data(), chartjs_.size(), "text/javascript; charset=utf-8");
  });
  s.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-cache");
    res.set_content(feed_.snapshot(seconds_now()), "application/json");
  });
  s.Get("/events", [this](const httplib::Request&, httplib::Response& res) {
    if (!feed_.try_join()) {
      res.status = 503;
      res.set_content("too many live clients (at most " + std::to_string(feed_.settings().max_clients) +
                          "; pam-monitor --http-clients)",
                      "text/plain");
      return;
    }
    res.set_header("Cache-Control", "no-cache");
    struct Stream {
      FeedCursor cursor;
      double last_write = 0;
      bool started = false;
    };
    auto st = std::make_shared<Stream>();
    const auto interval = std::chrono::duration<double>(1.0 / feed_.settings().rate);
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, st, interval](std::size_t, httplib::DataSink& sink) {
          if (st->started) {  // the first update goes out at once, the next ones at most `rate` a second
            std::unique_lock<std::mutex> lock(stop_m_);
            stop_cv_.wait_for(lock, interval, [this] { return stopping_; });
            if (stopping_) return false;
          }
          std::string frame;
          if (!st->started) frame = "retry: 1000\n\n";  // the browser reconnects after 1 s if we go away
          st->started = true;
          const double now = seconds_now();
          if (auto u = feed_.update(st->cursor, now)) {
            frame += "data: " + *u + "\n\n";
          } else if (now - st->last_write >= kKeepAliveEvery) {
            frame += ": keep-alive\n\n";
          }
          if (frame.empty()) return true;
          st->last_write = now;
          return sink.write(frame.data(), frame.size());  // false (client gone or too slow): close
        },
        [this](bool) { feed_.leave(); });
  });
}

void LiveServer::start() {
  server_ = std::make_unique<httplib::Server>();
  // One thread per stream and a few for the page's files; keep-alive short, so idle connections
  // do not hold the threads the streams need.
  const std::size_t threads = feed_.settings().max_clients + 4;
  server_->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  server_->set_keep_alive_timeout(1);
  // SO_REUSEADDR only: a restarted monitor gets its port back at once, but a second monitor on the
  // same port is refused (httplib's default, SO_REUSEPORT, would let both listen and split the browsers).
  server_->set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  const auto wt = std::chrono::duration<double>(o_.write_timeout);
  server_->set_write_timeout(std::chrono::duration_cast<std::chrono::microseconds>(wt));
  routes();
  if (o_.port == 0) {
    port_ = server_->bind_to_any_port("127.0.0.1");
    if (port_ <= 0) throw std::runtime_error("live page: cannot listen on 127.0.0.1 (any port)");
  } else {
    if (!server_->bind_to_port("127.0.0.1", o_.port))
      throw std::runtime_error("live page: cannot listen on 127.0.0.1:" + std::to_string(o_.port) +
                               " (in use? pam-monitor --http-port N, 0 = off)");
    port_ = o_.port;
  }
  listening_done_ = false;
  thread_ = std::thread([this] {
    server_->listen_after_bind();
    listening_done_ = true;
  });
  // httplib's stop() does nothing until the listening loop runs: a stop() right after start()
  // would leave that loop in accept() for good (seen: a test's TearDown hung). Wait for it.
  for (int i = 0; i < 2000 && !server_->is_running() && !listening_done_; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

void LiveServer::stop() {
  if (!server_) return;
  {
    const std::lock_guard<std::mutex> lock(stop_m_);
    stopping_ = true;
  }
  stop_cv_.notify_all();
  // Until the listening loop has returned (stop() is a no-op before it runs, see start()).
  for (int i = 0; i < 5000 && thread_.joinable() && !listening_done_; ++i) {
    server_->stop();
    if (!listening_done_) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (thread_.joinable()) thread_.join();
  server_.reset();
}

}  // namespace pam::services
