#include "services/common/liveness.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "util/clock.hpp"

namespace pam::services {

Liveness::Liveness(std::string heartbeat_file) : file_(std::move(heartbeat_file)) {
  std::uint64_t usec = 0;
  // sd_watchdog_enabled: > 0 when WATCHDOG_USEC is set for this process (WATCHDOG_PID, if set, is ours).
  if (sd_watchdog_enabled(0, &usec) > 0) watchdog_usec_ = usec;
  if (watchdog_usec_ > 0) every_ = std::min(1.0, static_cast<double>(watchdog_usec_) * 1e-6 / 2.0);
}

void Liveness::ready() {
  if (const int r = sd_notify(0, "READY=1"); r < 0)
    error_ = std::string("sd_notify READY=1 failed: ") + std::strerror(-r);
  beat();
}

void Liveness::beat() {
  const double now = util::monotonic_seconds();
  if (now - last_ < every_) return;
  last_ = now;
  if (watchdog_usec_ > 0) {
    if (const int r = sd_notify(0, "WATCHDOG=1"); r < 0)
      error_ = std::string("sd_notify WATCHDOG=1 failed: ") + std::strerror(-r);
  }
  if (file_.empty()) return;
  // Touch: create if needed, then set its times to now.
  const int fd = ::open(file_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    error_ = "cannot write " + file_ + ": " + std::strerror(errno);
    return;
  }
  if (::futimens(fd, nullptr) != 0) error_ = "cannot touch " + file_ + ": " + std::strerror(errno);
  ::close(fd);
}

}  // namespace pam::services
