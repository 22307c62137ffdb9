// The live page: its routes, the Host check, the event streams and their replacement, over the
// bounded HTTP transport of live_http.hpp.
#include "services/monitor/live_server.hpp"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "services/monitor/live_http.hpp"
#include "services/monitor/web_assets.hpp"
#include "util/clock.hpp"

namespace pam::services {

using namespace live_http;

namespace {

constexpr double kKeepAliveEvery = 5.0;           // [s] an SSE comment when nothing is new, so a dead client is noticed
constexpr int kReconnectAfterReplacedMs = 30000;  // SSE retry sent to a stream a newer browser replaced

// The page loads /js/chart.js, /live.js and /live.css and opens /events: nothing else, nothing inline.
constexpr const char* kContentSecurityPolicy =
    "default-src 'none'; script-src 'self'; style-src 'self'; connect-src 'self'; img-src 'self' data:; "
    "base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

bool iequals(const std::string& a, const std::string& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

// A refusal: the status, a one-line reason, and the connection closed after it (a body may follow).
void refuse(const httplib::Request& req, httplib::Response& res, int status, const std::string& why) {
  res.status = status;
  res.set_header("Connection", "close");
  res.set_content(why + "\n", "text/plain");
  if (!t_connection) return;
  t_connection->close_after = true;
  const std::string length = req.get_header_value("Content-Length");
  t_connection->linger = req.has_header("Transfer-Encoding") || (!length.empty() && length != "0");
}

}  // namespace

struct LiveServer::Stream {
  FeedCursor cursor;
  double last_write = 0;
  bool started = false;
  bool replaced = false;  // a newer browser took this place (under stop_m_)
};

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
  // Before anything is routed or read beyond the headers: the Host, the body, the method.
  s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    using H = httplib::Server::HandlerResponse;
    const std::size_t hosts = req.get_header_value_count("Host");
    if (hosts != 1) {
      refuse(req, res, 400, hosts == 0 ? "a Host header is required" : "more than one Host header");
      return H::Handled;
    }
    if (!host_ok(req.get_header_value("Host"))) {
      refuse(req, res, 421,
             "this server answers to http://127.0.0.1:" + std::to_string(port_) +
                 "/ and http://localhost:" + std::to_string(port_) + "/ only");
      return H::Handled;
    }
    if (req.has_header("Transfer-Encoding")) {
      refuse(req, res, 413, "a request body of unknown length (the page sends none)");
      return H::Handled;
    }
    if (req.has_header("Content-Length")) {
      const std::string v = req.get_header_value("Content-Length");
      if (v.empty() || v.size() > 19 || v.find_first_not_of("0123456789") != std::string::npos) {
        refuse(req, res, 400, "Content-Length is not a number");
        return H::Handled;
      }
      if (std::stoull(v) > o_.max_body) {
        refuse(req, res, 413,
               "a request body of " + v + " bytes; at most " + std::to_string(o_.max_body) + " (the page sends none)");
        return H::Handled;
      }
    }
    if (req.method != "GET" && req.method != "HEAD") {
      refuse(req, res, 405, "only GET and HEAD");
      res.set_header("Allow", "GET, HEAD");
      return H::Handled;
    }
    return H::Unhandled;
  });
  routes_at("", !o_.rigs_index);
  if (!o_.rig.empty()) {
    const std::string at = "/rig/" + o_.rig;
    routes_at(at, true);
    s.Get(at, [at](const httplib::Request&, httplib::Response& res) { res.set_redirect(at + "/", 301); });
  }
  if (o_.rigs_index)
    s.Get("/", [this](const httplib::Request& req, httplib::Response& res) {
      res.set_header("Cache-Control", "no-cache");
      res.set_content(index_html(req.get_header_value("Host")), "text/html; charset=utf-8");
    });
}

void LiveServer::routes_at(const std::string& prefix, bool page_at_root) {
  httplib::Server& s = *server_;
  for (const WebAsset& a : web_assets()) {
    const auto serve = [a](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-cache");
      res.set_content(a.body.data(), a.body.size(), std::string(a.content_type).c_str());
    };
    s.Get(prefix + std::string(a.path), serve);
    if (a.path == "/index.html" && page_at_root) s.Get(prefix + "/", serve);
  }
  s.Get(prefix + "/js/chart.js", [this](const httplib::Request&, httplib::Response& res) {
    if (chartjs_.empty()) {
      res.status = 404;
      res.set_content("Chart.js not found at " + o_.chartjs_file + " (install libjs-chart.js)", "text/plain");
      return;
    }
    res.set_header("Cache-Control", "max-age=3600");
    res.set_content(chartjs_.data(), chartjs_.size(), "text/javascript; charset=utf-8");
  });
  s.Get(prefix + "/api/state", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-cache");
    res.set_content(feed_.snapshot(seconds_now()), "application/json");
  });
  s.Get(prefix + "/events", [this](const httplib::Request&, httplib::Response& res) {
    if (!take_stream_place()) {
      res.status = 503;
      res.set_content("too many live clients (at most " + std::to_string(feed_.settings().max_clients) +
                          "; pam-monitor --http-clients)",
                      "text/plain");
      return;
    }
    res.set_header("Cache-Control", "no-cache");
    auto st = std::make_shared<Stream>();
    {
      const std::lock_guard<std::mutex> lock(stop_m_);
      streams_.push_back(st);
    }
    const auto interval = std::chrono::duration<double>(1.0 / feed_.settings().rate);
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, st, interval](std::size_t, httplib::DataSink& sink) {
          bool replaced = false;
          {
            std::unique_lock<std::mutex> lock(stop_m_);
            if (st->started)  // the first update goes out at once, the next ones at most `rate` a second
              stop_cv_.wait_for(lock, interval, [this, &st] { return stopping_ || st->replaced; });
            if (stopping_) return false;
            replaced = st->replaced;
          }
          if (replaced) {  // tell the browser to wait before it comes back, then close
            const std::string frame = "retry: " + std::to_string(kReconnectAfterReplacedMs) +
                                      "\nevent: replaced\ndata: a newer browser took this place (at most " +
                                      std::to_string(feed_.settings().max_clients) +
                                      " live pages at once; pam-monitor --http-clients)\n\n";
            sink.write(frame.data(), frame.size());
            return false;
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
        [this, st](bool) {
          {
            const std::lock_guard<std::mutex> lock(stop_m_);
            streams_.remove(st);
          }
          feed_.leave();
          stop_cv_.notify_all();  // a browser waiting for this place
        });
  });
}

bool LiveServer::take_stream_place() {
  if (feed_.try_join()) return true;
  {
    const std::lock_guard<std::mutex> lock(stop_m_);
    const auto oldest = std::find_if(streams_.begin(), streams_.end(), [](const auto& st) { return !st->replaced; });
    if (oldest == streams_.end() && streams_.empty()) return false;  // no stream of ours holds a place
    if (oldest != streams_.end()) {
      (*oldest)->replaced = true;
      ++replaced_;
      spdlog::info("live page: a new browser replaces the oldest of {} event streams", streams_.size());
    }
  }
  stop_cv_.notify_all();
  // The replaced stream ends at its next wake-up, or when its last write times out.
  const double end = seconds_now() + o_.write_timeout + 1.0;
  std::unique_lock<std::mutex> lock(stop_m_);
  while (!feed_.try_join()) {
    if (stopping_ || seconds_now() > end) return false;
    stop_cv_.wait_for(lock, std::chrono::milliseconds(20));
  }
  return true;
}

bool LiveServer::host_ok(const std::string& host) const {
  const std::string p = std::to_string(port_);
  for (const char* name : {"127.0.0.1", "localhost"}) {
    if (iequals(host, std::string(name) + ":" + p)) return true;
    if (port_ == 80 && iequals(host, name)) return true;
  }
  return false;
}

void LiveServer::configure() {
  {
    const std::lock_guard<std::mutex> lock(stop_m_);
    stopping_ = false;
  }
  server_ = std::make_unique<GuardedServer>(o_, refused_);
  // One thread per stream and `workers` for the page's requests, at most max_queued connections
  // waiting (503 beyond); keep-alive short, so idle connections do not hold the threads.
  const std::size_t threads = feed_.settings().max_clients + std::max<std::size_t>(o_.workers, 1);
  const std::size_t queued = o_.max_queued;
  server_->new_task_queue = [threads, queued] { return new BoundedPool(threads, queued); };
  server_->set_keep_alive_timeout(1);
  server_->set_payload_max_length(o_.max_body);
  const auto rt = std::chrono::duration<double>(o_.read_timeout);
  server_->set_read_timeout(std::chrono::duration_cast<std::chrono::microseconds>(rt));
  // SO_REUSEADDR only: a restarted monitor gets its port back at once, but a second monitor on the
  // same port is refused (httplib's default, SO_REUSEPORT, would let both listen and split the browsers).
  server_->set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  const auto wt = std::chrono::duration<double>(o_.write_timeout);
  server_->set_write_timeout(std::chrono::duration_cast<std::chrono::microseconds>(wt));
  // On every answer, refusals included (issue 26): no content sniffing, no framing by another
  // page (clickjacking), scripts, styles and connections from this origin only, no referrer.
  server_->set_default_headers({{"X-Content-Type-Options", "nosniff"},
                                {"Content-Security-Policy", kContentSecurityPolicy},
                                {"X-Frame-Options", "DENY"},
                                {"Referrer-Policy", "no-referrer"}});
  routes();
}

bool LiveServer::serve_connection(int fd) {
  if (!server_) {
    configure();
    port_ = o_.port;  // the port the Host header must name
  }
  return static_cast<GuardedServer&>(*server_).serve_fd(fd);
}

void LiveServer::start() {
  configure();
  if (o_.port == 0) {
    port_ = server_->bind_to_any_port("127.0.0.1");
    if (port_ <= 0) throw std::runtime_error("live page: cannot listen on 127.0.0.1 (any port)");
  } else {
    if (!server_->bind_to_port("127.0.0.1", o_.port))
      throw std::runtime_error("live page: cannot listen on 127.0.0.1:" + std::to_string(o_.port) +
                               " (in use? pam-monitor --http-port N, 0 = off)");
    port_ = o_.port;
  }
  static_cast<GuardedServer&>(*server_).set_backlog(64);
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

void LiveServer::set_rigs(std::vector<RigPage> rigs) {
  const std::lock_guard<std::mutex> lock(rigs_m_);
  rigs_ = std::move(rigs);
}

// The index of pam-monitor --rigs: a link per rig to its page at /rig/<name>/ of its own port, on the
// host the browser asked for (127.0.0.1 or localhost: the Host check let nothing else through).
std::string LiveServer::index_html(const std::string& host) const {
  const std::string name = host.substr(0, host.rfind(':'));
  std::string items;
  {
    const std::lock_guard<std::mutex> lock(rigs_m_);
    for (const RigPage& r : rigs_) {
      const std::string url = "http://" + name + ":" + std::to_string(r.port) + "/rig/" + r.rig + "/";
      items += "<li><a href=\"" + url + "\">" + r.rig + "</a> <span class=\"hint\">" + url + "</span></li>\n";
    }
  }
  if (items.empty()) items = "<li>no rig's page listens yet</li>\n";
  return "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>pam-ilc: the rigs</title>\n"
         "<link rel=\"stylesheet\" href=\"live.css\">\n</head>\n<body>\n<h1>pam-ilc: the rigs of this "
         "monitor</h1>\n<ul "
         "id=\"rigs\">\n" +
         items + "</ul>\n</body>\n</html>\n";
}

LivePage start_live_page(const LiveSettings& s, const LiveServerOptions& o) {
  LivePage p;
  p.feed = std::make_unique<LiveFeed>(s);
  try {
    p.server = std::make_unique<LiveServer>(*p.feed, o);
    p.server->start();
    spdlog::info(
        "rig '{}': live page on http://127.0.0.1:{}/ (every {}th sample, at most {} points per chart, {} updates/s)",
        s.rig, p.server->port(), p.feed->decimator().stride(), s.points, s.rate);
  } catch (const std::exception& x) {
    spdlog::warn("{}; going on without the live page", x.what());
    p.server.reset();
    p.feed.reset();
  }
  return p;
}

}  // namespace pam::services
