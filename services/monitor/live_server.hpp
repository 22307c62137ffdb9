// The live page's HTTP server (cpp-httplib), a thin shell over LiveFeed, on 127.0.0.1 only:
//   /                 the page (services/monitor/web/, compiled in)
//   /js/chart.js      Chart.js, read from Debian's libjs-chart.js
//   /events           Server-Sent Events: one JSON update per message, at most LiveSettings::rate per second
//   /api/state        the whole state as one JSON document
// It runs on its own threads; a stream that cannot be written within the write timeout (a slow or
// dead browser) is closed, and at most LiveSettings::max_clients streams run at once (503 beyond).
#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "services/monitor/live_feed.hpp"

namespace httplib {
class Server;
}

namespace pam::services {

struct LiveServerOptions {
  int port = 8787;              // 0: any free port (see port())
  std::string chartjs_file;     // Chart.js (UMD build)
  double write_timeout = 2.0;   // [s] a client that takes longer to accept a message is dropped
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
  int port() const noexcept { return port_; }

 private:
  void routes();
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
};

}  // namespace pam::services
