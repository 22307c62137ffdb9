// A histogram of durations in 1 us bins over [lo, hi), preallocated: record() allocates nothing,
// takes no lock and makes no call (one writer). pam-plant's real-time timing uses it: the command's
// response time and lateness, the tick's wake-up (tests/README.md: Real time). Values outside [lo, hi) are
// counted in an under or over bin; the exact minimum and maximum are kept beside the bins.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace pam::util {

class LatencyHistogram {
 public:
  // lo_s < hi_s, in seconds; one bin per microsecond between them (allocated and touched here).
  LatencyHistogram(double lo_s, double hi_s)
      : lo_us_(static_cast<std::int64_t>(std::floor(lo_s * 1e6))),
        bins_(static_cast<std::size_t>(
                  std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(hi_s * 1e6)) - lo_us_)),
              0) {}

  void record(double seconds) noexcept {
    if (!std::isfinite(seconds)) return;
    ++count_;
    min_ = std::min(min_, seconds);
    max_ = std::max(max_, seconds);
    const double us = std::floor(seconds * 1e6) - static_cast<double>(lo_us_);
    if (us < 0.0) {
      ++under_;
    } else if (us >= static_cast<double>(bins_.size())) {
      ++over_;
    } else {
      ++bins_[static_cast<std::size_t>(us)];
    }
  }

  std::uint64_t count() const noexcept { return count_; }
  double min() const noexcept { return count_ ? min_ : std::numeric_limits<double>::quiet_NaN(); }
  double max() const noexcept { return count_ ? max_ : std::numeric_limits<double>::quiet_NaN(); }

  // The q-quantile (0 < q <= 1) in seconds: the upper edge of the 1 us bin holding the value of rank
  // ceil(q * count), so within 1 us above the true value; the exact min/max when the rank falls
  // under/over the range (or is the last). NaN when empty.
  double quantile(double q) const noexcept {
    if (count_ == 0) return std::numeric_limits<double>::quiet_NaN();
    const auto rank = static_cast<std::uint64_t>(std::max(1.0, std::ceil(q * static_cast<double>(count_))));
    if (rank >= count_) return max_;
    if (rank <= under_) return min_;
    std::uint64_t seen = under_;
    for (std::size_t i = 0; i < bins_.size(); ++i) {
      seen += bins_[i];
      if (seen >= rank) return std::min(max_, static_cast<double>(lo_us_ + static_cast<std::int64_t>(i) + 1) * 1e-6);
    }
    return max_;  // in the over bin
  }

 private:
  std::int64_t lo_us_;
  std::vector<std::uint32_t> bins_;
  std::uint64_t count_ = 0;
  std::uint64_t under_ = 0;
  std::uint64_t over_ = 0;
  double min_ = std::numeric_limits<double>::infinity();
  double max_ = -std::numeric_limits<double>::infinity();
};

}  // namespace pam::util
