// The monotonic clock in seconds, as every service's loop and time-out uses it.
#pragma once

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

}  // namespace pam::util
