// Which samples of an iteration the live page gets: every stride-th one, the same samples for every
// chart, with stride = ceil(samples / points), so an iteration of `samples` samples gives at most
// `points` points per chart (ceil(samples / stride) <= points). 70,000 samples and 500 points:
// stride 140, 500 points, one every 14 ms at Ts = 0.1 ms.
#pragma once

#include <cstdint>
#include <stdexcept>

namespace pam::services {

class Decimator {
 public:
  Decimator(std::uint64_t samples, std::uint64_t points) {
    if (points == 0) throw std::invalid_argument("live page: points per chart must be at least 1");
    stride_ = samples <= points ? 1 : (samples + points - 1) / points;
  }
  std::uint64_t stride() const noexcept { return stride_; }
  bool keep(std::uint64_t sample) const noexcept { return sample % stride_ == 0; }
  // Points an iteration of `samples` samples gives.
  std::uint64_t points_for(std::uint64_t samples) const noexcept { return (samples + stride_ - 1) / stride_; }

 private:
  std::uint64_t stride_ = 1;
};

}  // namespace pam::services
