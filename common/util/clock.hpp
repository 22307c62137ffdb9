// The monotonic clock in seconds, as every service's loop and time-out uses it.
#pragma once

#include <time.h>

#include <atomic>
#include <cerrno>
#include <chrono>

namespace pam::util {

// Seconds on std::chrono::steady_clock (an arbitrary origin: only differences mean something).
inline double monotonic_seconds() noexcept {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Seconds since a steady_clock time point.
inline double seconds_since(std::chrono::steady_clock::time_point t) noexcept {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Sleeps until `t` on the monotonic clock (steady_clock's, CLOCK_MONOTONIC), an absolute time, so
// that a loop's period does not drift with its own work (pam-plant's tick thread). A signal ends
// the sleep early only once `*stop` is set.
inline void sleep_until_monotonic(double t, const std::atomic<bool>* stop = nullptr) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t);
  ts.tv_nsec = static_cast<long>((t - static_cast<double>(ts.tv_sec)) * 1e9);
  if (ts.tv_nsec >= 1000000000L) ts.tv_sec += 1, ts.tv_nsec -= 1000000000L;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR && !(stop && *stop)) {
  }
}

}  // namespace pam::util
