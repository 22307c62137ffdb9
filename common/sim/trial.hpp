// The trial's settings (trial.*): how long an iteration is, its period, how many, the seed. Plain
// values (config/experiment.hpp includes this header, not the runner's).
#pragma once

#include <cstdint>

namespace pam::sim {

struct TrialParams {
  double duration = 7.0;  // T [s]
  double period = 1e-4;   // control period Ts [s]; common/math/PAPER.md: Period sweep
  std::uint32_t iterations = 15;
  std::uint64_t seed = 1;
  std::uint64_t samples() const noexcept;  // round(T / Ts)
};

}  // namespace pam::sim
