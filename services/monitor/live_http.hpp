#pragma once
// The live page's HTTP transport around cpp-httplib (live_server.cpp's only user): a connection
// bounded in bytes and time per request, the server that hands each accepted socket to one, and
// the bounded pool of threads that serve them. The page itself (routes, the Host check, streams)
// is in live_server.cpp.
#include <httplib.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "util/clock.hpp"

namespace pam::services::live_http {

inline double seconds_now() { return util::monotonic_seconds(); }

// Waits until fd is readable (POLLIN) or writable (POLLOUT), at most `seconds`. False on timeout or error.
inline bool wait_for(int fd, short events, double seconds) {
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

inline void address_of(int fd, bool peer, std::string& ip, int& port) {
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
inline thread_local Connection* t_connection = nullptr;
// Set by BoundedPool while it runs a task on the accepting thread: refuse that connection at once.
inline thread_local bool t_refuse = false;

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

}  // namespace pam::services::live_http
