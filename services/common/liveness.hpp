// A service's main loop says it is alive, to whoever supervises it: systemd (sd_notify READY=1 at
// start, WATCHDOG=1 at least twice per WatchdogSec= when the unit sets it: NOTIFY_SOCKET and
// WATCHDOG_USEC in the environment) and pamctl (the mtime of RUN_DIR/NAME.alive, which its
// supervisor watches: a file silent for PAMCTL_LIVENESS seconds gets the service killed and
// restarted). A loop that stops calling beat() is a hung service, whatever its threads do.
#pragma once

#include <cstdint>
#include <string>

namespace pam::services {

class Liveness {
 public:
  // `heartbeat_file`: touched at most once a second by beat() (empty: none).
  explicit Liveness(std::string heartbeat_file);
  // Start-up is over (READY=1).
  void ready();
  // The main loop made progress. Cheap when called often: acts at most once a second (or twice per
  // watchdog period, if that is shorter).
  void beat();
  // The last error of a notification or of the heartbeat file (empty: none).
  const std::string& last_error() const noexcept { return error_; }
  // systemd's watchdog period from WATCHDOG_USEC (0: none).
  std::uint64_t watchdog_usec() const noexcept { return watchdog_usec_; }

 private:
  std::string file_;
  std::uint64_t watchdog_usec_ = 0;
  double every_ = 1.0;
  double last_ = -1e9;
  std::string error_;
};

}  // namespace pam::services
