// FNV-1a (64 bit), the one hash of the project: the checksum of a stored or transferred profile
// (its doubles' bytes) and the lineage hash of an experiment's text (config/lineage.cpp).
// Header-only and dependency-free, so the services that move profiles need not link the store.
#pragma once

#include <cstddef>
#include <cstdint>

namespace pam::util {

constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ULL;
constexpr std::uint64_t kFnvPrime = 0x100000001b3ULL;

inline std::uint64_t fnv1a(const void* data, std::size_t bytes, std::uint64_t h = kFnvOffset) noexcept {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= kFnvPrime;
  }
  return h;
}

// FNV-1a of the same bytes from two states at once, in one pass (a chunk's own checksum and the
// running checksum of the whole profile): two independent multiply chains, so about the time of one.
inline void fnv1a_two(const void* data, std::size_t bytes, std::uint64_t& a, std::uint64_t& b) noexcept {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t x = a, y = b;
  for (std::size_t i = 0; i < bytes; ++i) {
    x = (x ^ p[i]) * kFnvPrime;
    y = (y ^ p[i]) * kFnvPrime;
  }
  a = x;
  b = y;
}

// The checksum of `count` doubles as they lie in memory (store and transfer compare it).
inline std::uint64_t profile_checksum(const double* data, std::size_t count) noexcept {
  return fnv1a(data, count * sizeof(double));
}

}  // namespace pam::util
