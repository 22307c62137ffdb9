// When to send again a request that got no answer: soon at first, then less and less often. The
// first copies of a request made just after start-up go out before DDS has matched the peer's reader
// (discovery and the security handshake take a few hundred ms) and are lost; a fixed interval of a
// second made every pam-controller start wait about a second for pam-memory's first answer. So the
// interval starts at `first` and doubles after each send up to `cap` (the old fixed interval), which
// a peer that is there but slow (homing, a commit on a busy disk) sees from then on. A peer that
// dedupes by request id (pam-memory, pam-plant) answers a copy as it answered the first.
#pragma once

#include <algorithm>

namespace pam::util {

class Resend {
 public:
  Resend(double first, double cap) noexcept : first_(first), cap_(std::max(cap, first)), interval_(first) {}
  // True when a copy is due at `now` (the first call: always); then counts it as sent.
  bool due(double now) noexcept {
    if (sent_ && now - last_ < interval_ - 1e-9) return false;  // (1 ns: clocks summed from steps)
    if (sent_) interval_ = std::min(2.0 * interval_, cap_);
    sent_ = true;
    last_ = now;
    return true;
  }
  // Seconds from `now` until the next copy is due (0: due now).
  double until_due(double now) const noexcept {
    if (!sent_) return 0.0;
    return std::max(0.0, last_ + interval_ - now);
  }
  // How long a loop that also polls for the answer may wait at `now`: until the next copy is due, at
  // least 10 ms (no busy loop), at most `longest`.
  double wait_for(double now, double longest) const noexcept {
    return std::min(longest, std::max(0.01, until_due(now)));
  }
  // Starts over (a new request).
  void reset() noexcept {
    sent_ = false;
    interval_ = first_;
  }

 private:
  double first_, cap_, interval_;
  double last_ = 0.0;
  bool sent_ = false;
};

}  // namespace pam::util
