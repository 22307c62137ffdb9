// CRC-32 of MCAP's records (IEEE 802.3, reflected polynomial 0xEDB88320: the one zlib and the spec
// use), shared by McapWriter (Data End, the summary, each chunk) and McapReader (each chunk).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace pam::io::mcap_crc {

constexpr std::array<uint32_t, 256> make_table() {
  std::array<uint32_t, 256> table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
inline constexpr auto kTable = make_table();
inline constexpr uint32_t kInit = 0xFFFFFFFFU;  // running value; the CRC is its complement

inline uint32_t update(uint32_t crc, const uint8_t* p, size_t n) noexcept {
  for (size_t i = 0; i < n; ++i) crc = kTable[(crc ^ p[i]) & 0xFFU] ^ (crc >> 8);
  return crc;
}
inline uint32_t of(const uint8_t* p, size_t n) noexcept { return update(kInit, p, n) ^ kInit; }

}  // namespace pam::io::mcap_crc
