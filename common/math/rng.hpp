// Counter-based random numbers: every draw is a pure function of (seed, iteration, stream,
// index), so iteration k of a run can be replayed on its own, bit for bit, after a crash.
#pragma once

#include <cstdint>

namespace pam::math {

// The SplitMix64 finaliser: a bijective 64-bit mix with good avalanche.
inline std::uint64_t mix64(std::uint64_t z) noexcept {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

enum class RandomStream : std::uint64_t { InitialState = 1, Disturbance = 2 };

// Uniform on [0, 1): the index-th draw of a stream of iteration `iteration` of run `seed`.
inline double uniform01(std::uint64_t seed, std::uint64_t iteration, RandomStream stream,
                        std::uint64_t index) noexcept {
  std::uint64_t h = mix64(seed);
  h = mix64(h ^ iteration);
  h = mix64(h ^ static_cast<std::uint64_t>(stream));
  h = mix64(h ^ index);
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

}  // namespace pam::math
