// The live page's HTTP server (cpp-httplib), a thin shell over LiveFeed, on 127.0.0.1 only:
//   /                 the page (services/monitor/web/, compiled in)
//   /js/chart.js      Chart.js, read from Debian's libjs-chart.js
//   /events           Server-Sent Events: one JSON update per message, at most LiveSettings::rate per second
//   /api/state        the whole state as one JSON document
// With LiveServerOptions::rig set, the same also under /rig/<rig>/ (the page's paths are relative);
// with `rigs_index` (the first rig of pam-monitor --rigs), / is an index linking every rig's page.
// It runs on its own threads; a stream that cannot be written within the write timeout (a slow or
// dead browser) is closed.
//
// Bad clients (issue 11, item 4), each bounded so that the page keeps being served:
//   - the Host header must be 127.0.0.1:PORT or localhost:PORT (without the port when it is 80):
//     anything else 421, none or two 400 (a page of another site in the browser cannot read ours
//     by pointing a name at 127.0.0.1, DNS rebinding);
//   - only GET and HEAD (405); a request body is refused above max_body bytes, or of unknown length
//     (chunked), with 413 before any of it is read; the request line and headers at most max_head bytes;
//   - the whole request must arrive within read_timeout of its first byte, and the first byte
//     within the keep-alive time (1 s): a slow client holds a thread for about 3 s at most;
//   - a bounded thread pool: max_clients threads for the streams plus `workers` for the rest, and at
//     most max_queued connections waiting for one; a connection beyond that gets 503 at once;
//   - event streams are capped separately (LiveSettings::max_clients): when they are all taken, a
//     new browser replaces the oldest stream, which is told to wait 30 s before it reconnects
//     (SSE retry). The newest browser is the one someone is looking at; an old tab left open, or a
//     client that opened streams and reads nothing, no longer locks everybody out. 503 only when no
//     place frees within write_timeout + 1 s.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "services/monitor/live_feed.hpp"

namespace httplib {
class Server;
}

namespace pam::services {

struct LiveServerOptions {
  int port = 8787;               // 0: any free port (see port())
  std::string chartjs_file;      // Chart.js (UMD build)
  double write_timeout = 2.0;    // [s] a client that takes longer to accept a message is dropped
  double read_timeout = 2.0;     // [s] a request's line, headers and body, from its first byte
  std::size_t workers = 16;      // threads for the page's requests, beside one per event stream
  std::size_t max_queued = 32;   // connections waiting for a thread; beyond: 503 at once
  std::size_t max_body = 4096;   // [bytes] of a request body (the page sends none): beyond, 413
  std::size_t max_head = 16384;  // [bytes] request line and headers: beyond, the connection is closed
  std::string rig;               // non-empty: the page is also at /rig/<rig>/ (a name of [A-Za-z0-9_-])
  bool rigs_index = false;       // / is the index of set_rigs() (the page stays at /rig/<rig>/)
};

// A rig's page in the index: its name and the port of its server.
struct RigPage {
  std::string rig;
  int port = 0;
};

class LiveServer {
 public:
  LiveServer(LiveFeed& feed, LiveServerOptions o);
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  // Binds 127.0.0.1:port and serves on a thread of its own. Throws std::runtime_error with the
  // reason when it cannot (port in use, Chart.js missing is only a warning on the page).
  void start();
  void stop();
  // Serves one connection on `fd` (an end of a socketpair) on the calling thread, with the same
  // routes and limits, without listening anywhere: the fuzz harness's way in
  // (tests/fuzz/http_request_fuzz.cpp). The Host header must name options.port. Closes fd.
  bool serve_connection(int fd);
  int port() const noexcept { return port_; }
  // The rigs the index at / links (rigs_index), once their servers listen.
  void set_rigs(std::vector<RigPage> rigs);
  // Event streams replaced by a newer browser, and connections refused because every thread and
  // queue place was taken (503), since start().
  std::uint64_t streams_replaced() const noexcept { return replaced_.load(); }
  std::uint64_t connections_refused() const noexcept { return refused_.load(); }

 private:
  struct Stream;     // one event stream (live_server.cpp)
  void configure();  // the server, its limits and routes, not bound
  void routes();
  void routes_at(const std::string& prefix, bool page_at_root);  // the page's routes under prefix
  std::string index_html(const std::string& host) const;
  bool host_ok(const std::string& host) const;
  bool take_stream_place();  // try_join, replacing the oldest stream if need be
  LiveFeed& feed_;
  LiveServerOptions o_;
  std::string chartjs_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  std::atomic<bool> listening_done_{false};  // the listening thread has returned
  int port_ = 0;
  std::mutex stop_m_;
  std::condition_variable stop_cv_;
  bool stopping_ = false;
  std::list<std::shared_ptr<Stream>> streams_;  // open event streams, oldest first (under stop_m_)
  std::atomic<std::uint64_t> replaced_{0}, refused_{0};
  mutable std::mutex rigs_m_;
  std::vector<RigPage> rigs_;  // (under rigs_m_)
};

// One rig's live page: its feed and its server, started. Both empty when the port cannot be had:
// logged as a warning, as the monitor's files matter more than its page.
struct LivePage {
  std::unique_ptr<LiveFeed> feed;
  std::unique_ptr<LiveServer> server;
};
LivePage start_live_page(const LiveSettings& s, const LiveServerOptions& o);

}  // namespace pam::services
