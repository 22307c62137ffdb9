// The live page's request handling (services/monitor/live_server.hpp, issue 26): the input is
// the bytes a browser (or anything on the host) sends on one connection, served by the project's
// own connection loop, routes, Host/length/method checks and event stream, through a socketpair
// (no socket is bound, nothing goes on a network). Properties: an answer, when there is one,
// starts with an HTTP/1.1 status line of a status the server is meant to send (never a 500: a
// handler that threw); every 256 inputs, a well-formed GET / is still answered 200 (no input
// leaves the server broken). The read side waits at most 60 ms, 10 ms after the last byte (a
// keep-alive connection or an event stream does not end by itself: the harness closes its end,
// the server's next read or write sees it and the connection ends).
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <set>
#include <string>
#include <thread>

#include "fuzz/fuzz_support.hpp"
#include "services/monitor/live_server.hpp"

using pam::services::LiveFeed;
using pam::services::LiveServer;
using pam::services::LiveServerOptions;
using pam::services::LiveSettings;

namespace {

LiveServer& server() {
  static LiveSettings s = [] {
    LiveSettings v;
    v.samples = 100;
    v.points = 10;
    v.max_clients = 2;
    v.rate = 100;
    return v;
  }();
  static LiveFeed feed(s);
  static LiveServer srv(feed, [] {
    pam::fuzz::quiet_logs();
    LiveServerOptions o;
    o.port = 8787;  // only named in the Host header: nothing listens
    o.chartjs_file = pam::fuzz::scratch_dir() + "/chart.js";
    std::ofstream(o.chartjs_file) << "window.Chart = function () {};\n";
    o.read_timeout = 0.05;
    o.write_timeout = 0.05;
    return o;
  }());
  return srv;
}

// Serves `request` on one connection; what came back within the wait.
std::string exchange(const std::uint8_t* data, std::size_t size) {
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) pam::fuzz::fail("socketpair");
  std::size_t done = 0;
  while (done < size) {  // inputs are at most a few tens of kB: within the socket buffer
    const ssize_t n = ::send(sv[0], data + done, size - done, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  // (Not half-closed: a client that shuts its sending side is taken for gone, as httplib does.)
  std::thread t([fd = sv[1]] { server().serve_connection(fd); });
  std::string got;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(60);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{sv[0], POLLIN, 0};
    // 10 ms without a byte once the answer came: done (a keep-alive connection stays open).
    if (::poll(&p, 1, got.empty() ? static_cast<int>(left.count()) : 10) <= 0) break;
    char buf[8192];
    const ssize_t n = ::recv(sv[0], buf, sizeof buf, 0);
    if (n <= 0) break;  // the server closed the connection
    if (got.size() < (1u << 20)) got.append(buf, static_cast<std::size_t>(n));
  }
  ::close(sv[0]);
  t.join();
  return got;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static std::size_t runs = 0;
  const std::string answer = exchange(data, size);
  if (!answer.empty()) {
    PAM_FUZZ_CHECK(answer.rfind("HTTP/1.1 ", 0) == 0 && answer.size() >= 12);
    static const std::set<std::string> allowed = {"200", "400", "404", "405", "413", "414", "421", "431", "503"};
    PAM_FUZZ_CHECK(allowed.count(answer.substr(9, 3)) == 1);
  }
  if (++runs % 256 == 0) {
    const std::string ok = "GET / HTTP/1.1\r\nHost: 127.0.0.1:8787\r\nConnection: close\r\n\r\n";
    const std::string a = exchange(reinterpret_cast<const std::uint8_t*>(ok.data()), ok.size());
    PAM_FUZZ_CHECK(a.rfind("HTTP/1.1 200", 0) == 0);
  }
  return 0;
}
