#include "store/profile_codec.hpp"

#include <zstd.h>

#include <cstring>
#include <string>

namespace pam::store {

namespace {

constexpr char kMagic[4] = {'P', 'A', 'M', 'Z'};
constexpr std::uint8_t kVersion = 1;
constexpr std::size_t kHeader = 4 + 1 + 4 + 8;

void put(std::vector<std::uint8_t>& b, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint64_t get(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

}  // namespace

std::vector<std::uint8_t> encode_profile(const double* data, std::size_t count, std::size_t width, int level) {
  if (width == 0 || count % width != 0)
    throw CodecError("profile codec: " + std::to_string(count) + " values are not rows of " + std::to_string(width));
  const std::size_t samples = count / width;
  // The transform: column-major, XOR with the previous sample of the column, byte planes.
  std::vector<std::uint8_t> planes(count * 8);
  std::size_t k = 0;  // position in column-major order
  for (std::size_t c = 0; c < width; ++c) {
    std::uint64_t prev = 0;
    for (std::size_t s = 0; s < samples; ++s, ++k) {
      std::uint64_t bits;
      std::memcpy(&bits, data + s * width + c, 8);
      const std::uint64_t x = bits ^ prev;
      prev = bits;
      for (int b = 0; b < 8; ++b) planes[static_cast<std::size_t>(b) * count + k] = static_cast<std::uint8_t>(x >> (8 * b));
    }
  }
  std::vector<std::uint8_t> out;
  out.reserve(kHeader + ZSTD_compressBound(planes.size()));
  out.insert(out.end(), kMagic, kMagic + 4);
  out.push_back(kVersion);
  put(out, width, 4);
  put(out, count, 8);
  out.resize(kHeader + ZSTD_compressBound(planes.size()));
  const std::size_t z = ZSTD_compress(out.data() + kHeader, out.size() - kHeader, planes.data(), planes.size(), level);
  if (ZSTD_isError(z)) throw CodecError(std::string("profile codec: zstd: ") + ZSTD_getErrorName(z));
  out.resize(kHeader + z);
  return out;
}

std::vector<double> decode_profile(const std::uint8_t* bytes, std::size_t n) {
  if (n < kHeader || std::memcmp(bytes, kMagic, 4) != 0)
    throw CodecError("profile codec: not an encoded profile (no PAMZ header)");
  if (bytes[4] != kVersion) throw CodecError("profile codec: version " + std::to_string(bytes[4]) + " is not known");
  const std::size_t width = get(bytes + 5, 4), count = get(bytes + 9, 8);
  if (width == 0 || count % width != 0 || count > (std::size_t{1} << 32))
    throw CodecError("profile codec: a header of " + std::to_string(count) + " values of width " + std::to_string(width));
  const unsigned long long frame = ZSTD_getFrameContentSize(bytes + kHeader, n - kHeader);
  if (frame != count * 8) throw CodecError("profile codec: the frame does not hold " + std::to_string(count) + " values");
  std::vector<std::uint8_t> planes(count * 8);
  const std::size_t got = ZSTD_decompress(planes.data(), planes.size(), bytes + kHeader, n - kHeader);
  if (ZSTD_isError(got) || got != planes.size())
    throw CodecError(std::string("profile codec: the frame does not decode: ") +
                     (ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short"));
  const std::size_t samples = count / width;
  std::vector<double> data(count);
  std::size_t k = 0;
  for (std::size_t c = 0; c < width; ++c) {
    std::uint64_t prev = 0;
    for (std::size_t s = 0; s < samples; ++s, ++k) {
      std::uint64_t x = 0;
      for (int b = 0; b < 8; ++b) x |= static_cast<std::uint64_t>(planes[static_cast<std::size_t>(b) * count + k]) << (8 * b);
      const std::uint64_t bits = x ^ prev;
      prev = bits;
      std::memcpy(data.data() + s * width + c, &bits, 8);
    }
  }
  return data;
}

}  // namespace pam::store
