// (Over 15 KB: the HTTP shell and its limits - Host check, body and header bounds, the bounded
// connection pool, stream replacement - are one state machine around cpp-httplib; apart they would
// share most of their state.)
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

#include "services/monitor/web_assets.hpp"
#include "util/clock.hpp"

namespace pam::services {

namespace {

double seconds_now() { return util::monotonic_seconds(); }

constexpr double kKeepAliveEvery = 5.0;           // [s] an SSE comment when nothing is new, so a dead client is noticed
constexpr int kReconnectAfterReplacedMs = 30000;  // SSE retry sent to a stream a newer browser replaced

// Waits until fd is readable (POLLIN) or writable (POLLOUT), at most `seconds`. False on timeout or error.
bool wait_for(int fd, short events, double seconds) {
  pollfd p{fd, events, 0};
  const double end = seconds_now() + seconds;
  for (;;) {
    const double left = end - seconds_now();
    if (left < 0) return false;
    const int r = ::poll(&p, 1, static_cast<int>(left * 1000.0) + 1);
    if (r > 0) return (p.revents & (events | POLLHUP | POLLERR)) != 0;
    if (r == 0) return false;
    if (errno != EINTR) return false;
  }
}

void address_of(int fd, bool peer, std::string& ip, int& port) {
  sockaddr_in a{};
  socklen_t n = sizeof a;
  const int r = peer ? ::getpeername(fd, reinterpret_cast<sockaddr*>(&a), &n)
                     : ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  if (r != 0 || a.sin_family != AF_INET) return;
  char buf[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &a.sin_addr, buf, sizeof buf);
  ip = buf;
  port = ntohs(a.sin_port);
}

// One connection, as httplib's Stream: reads are buffered, bounded in bytes per request and by
// the request's deadline (not only per read: a client trickling one byte a second is cut off too);
// each write waits at most the write timeout.
class Connection final : public httplib::Stream {
 public:
  Connection(int fd, double write_timeout) : fd_(fd), write_timeout_(write_timeout) {}
  // A new request: `budget` bytes to be read within `timeout` seconds.
  void begin_request(double timeout, std::size_t budget) {
    deadline_ = seconds_now() + timeout;
    budget_ = budget;
  }
  std::size_t buffered() const noexcept { return len_ - off_; }

  bool is_readable() const override { return buffered() > 0 || wait_for(fd_, POLLIN, deadline_ - seconds_now()); }
  bool is_writable() const override { return wait_for(fd_, POLLOUT, write_timeout_); }
  ssize_t read(char* ptr, size_t size) override {
    if (off_ == len_) {
      off_ = len_ = 0;
      if (budget_ == 0) return -1;  // the request is larger than it may be: the connection is closed
      if (!wait_for(fd_, POLLIN, deadline_ - seconds_now())) return -1;
      const ssize_t n = ::recv(fd_, buf_, std::min(sizeof buf_, budget_), 0);
      if (n <= 0) return n;
      budget_ -= static_cast<std::size_t>(n);
      len_ = static_cast<std::size_t>(n);
    }
    const std::size_t n = std::min(size, len_ - off_);
    std::memcpy(ptr, buf_ + off_, n);
    off_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* ptr, size_t size) override {
    if (peer_closed()) return -1;  // as httplib's own stream: a browser gone is noticed at the next write
    std::size_t done = 0;
    while (done < size) {
      if (!wait_for(fd_, POLLOUT, write_timeout_)) return -1;
      const ssize_t n = ::send(fd_, ptr + done, size - done, MSG_NOSIGNAL);
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (n <= 0) return -1;
      done += static_cast<std::size_t>(n);
    }
    return static_cast<ssize_t>(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override { address_of(fd_, true, ip, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { address_of(fd_, false, ip, port); }
  socket_t socket() const override { return fd_; }
  // The peer has closed its end (an orderly close: a read would return 0).
  bool peer_closed() const {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 0) <= 0) return false;
    char byte;
    return ::recv(fd_, &byte, 1, MSG_PEEK | MSG_DONTWAIT) == 0;
  }

  bool close_after = false;  // a refused request: no other on this connection
  bool linger = false;       // ... and its body may still be coming: read some of it before closing

 private:
  int fd_;
  double write_timeout_;
  double deadline_ = 0;
  std::size_t budget_ = 0;
  char buf_[4096];
  std::size_t off_ = 0, len_ = 0;
};

// The connection of the request this thread is serving (set by GuardedServer around process_request).
thread_local Connection* t_connection = nullptr;
// Set by BoundedPool while it runs a task on the accepting thread: refuse that connection at once.
thread_local bool t_refuse = false;

const char kBusy[] =
    "HTTP/1.1 503 Service Unavailable\r\nConnection: close\r\nRetry-After: 1\r\nContent-Type: text/plain\r\n"
    "Content-Length: 45\r\n\r\nthe live page is busy: too many connections\r\n";

// httplib::Server with its connection loop replaced: the Connection stream above, the keep-alive
// wait ended by stop(), a refused request closing its connection, and the lingering close.
class GuardedServer final : public httplib::Server {
 public:
  GuardedServer(const LiveServerOptions& o, std::atomic<std::uint64_t>& refused) : o_(o), refused_(refused) {}
  // httplib listens with a backlog of 5: connections beyond wait for a SYN retry (1 s) before
  // accept() sees them. Listening again on the bound socket sets a longer one.
  void set_backlog(int n) { ::listen(svr_sock_, n); }
  // One connection on `sock`, on this thread, without a listening socket (the fuzz harness).
  bool serve_fd(int sock) {
    serving_fd_ = true;
    const bool r = process_and_close_socket(sock);
    serving_fd_ = false;
    return r;
  }

 private:
  bool process_and_close_socket(socket_t sock) override {
    if (t_refuse) {  // on the accepting thread: never block
      ++refused_;
      (void)!::send(sock, kBusy, sizeof kBusy - 1, MSG_NOSIGNAL | MSG_DONTWAIT);
      ::shutdown(sock, SHUT_RDWR);
      ::close(sock);
      return false;
    }
    Connection c(sock, o_.write_timeout);
    bool ret = false;
    for (std::size_t count = keep_alive_max_count_; count > 0 && serving(); --count) {
      if (!first_byte(c, sock)) break;
      c.begin_request(o_.read_timeout, o_.max_head + o_.max_body);
      bool closed = false;
      t_connection = &c;
      ret = process_request(c, count == 1, closed, nullptr);
      t_connection = nullptr;
      if (!ret || closed || c.close_after) break;
    }
    if (c.linger) {               // the client may still be sending the body we refused: read (and drop) a little of
      ::shutdown(sock, SHUT_WR);  // it, so that it reads our answer instead of a reset connection
      char sink[16384];
      std::size_t dropped = 0;
      const double end = seconds_now() + 0.5;
      while (dropped < (4u << 20) && wait_for(sock, POLLIN, end - seconds_now())) {
        const ssize_t n = ::recv(sock, sink, sizeof sink, 0);
        if (n <= 0) break;
        dropped += static_cast<std::size_t>(n);
      }
    }
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
    return ret;
  }
  // The next request's first byte, within the keep-alive time; false when none comes or stop() runs.
  bool first_byte(const Connection& c, int sock) const {
    if (c.buffered() > 0) return true;
    const double end = seconds_now() + static_cast<double>(keep_alive_timeout_sec_);
    while (serving()) {
      const double left = end - seconds_now();
      if (left <= 0) return false;
      pollfd p{sock, POLLIN, 0};
      const int r = ::poll(&p, 1, static_cast<int>(std::min(left, 0.05) * 1000.0) + 1);
      if (r > 0) return (p.revents & POLLIN) != 0;
      if (r < 0 && errno != EINTR) return false;
    }
    return false;
  }
  bool serving() const { return svr_sock_ != INVALID_SOCKET || serving_fd_; }
  const LiveServerOptions& o_;
  std::atomic<std::uint64_t>& refused_;
  bool serving_fd_ = false;
};

// httplib's thread pool, with a bound on the connections waiting: beyond max_queued, the task runs at
// once on the accepting thread in refusing mode (t_refuse), which answers 503 and closes.
class BoundedPool final : public httplib::TaskQueue {
 public:
  BoundedPool(std::size_t threads, std::size_t max_queued) : max_queued_(max_queued) {
    for (std::size_t i = 0; i < threads; ++i) threads_.emplace_back([this] { work(); });
  }
  void enqueue(std::function<void()> fn) override {
    {
      const std::lock_guard<std::mutex> lock(m_);
      if (!shutdown_ && jobs_.size() < max_queued_) {
        jobs_.push_back(std::move(fn));
        cv_.notify_one();
        return;
      }
    }
    t_refuse = true;
    fn();
    t_refuse = false;
  }
  void shutdown() override {
    {
      const std::lock_guard<std::mutex> lock(m_);
      shutdown_ = true;
    }
    cv_.notify_all();
    for (auto& t : threads_) t.join();
  }

 private:
  void work() {
    for (;;) {
      std::function<void()> fn;
      {
        std::unique_lock<std::mutex> lock(m_);
        cv_.wait(lock, [this] { return shutdown_ || !jobs_.empty(); });
        if (jobs_.empty()) return;  // shut down, nothing left (queued connections are still closed)
        fn = std::move(jobs_.front());
        jobs_.pop_front();
      }
      fn();
    }
  }
  std::size_t max_queued_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;
  std::vector<std::thread> threads_;
  bool shutdown_ = false;
};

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

}  // namespace pam::services
