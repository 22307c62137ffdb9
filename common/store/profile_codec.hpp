// pam::store profile codec: a learned profile (samples x width doubles, row by row as the laws
// keep it) stored in a fraction of its 8 bytes per value, losslessly: decode(encode(p)) has the
// bits of p, every one (NaN payloads and -0 included), so what the next iteration loads is what
// was committed (the distributed run stays byte-identical to pam-sim).
//
// The transform suits smooth profiles: column by column (a column is one parameter along the
// iteration, which changes little from one sample to the next), each value's 64 bits, read as an
// integer, minus a prediction from the samples before it (Transform below), the residual
// zigzag-mapped so that small negative residuals have zero high bytes too; the 8 bytes of every
// residual then go to 8 planes (all lowest bytes, ..., all highest bytes), so that the zero bytes
// line up, and each plane is compressed by zstd on its own, or stored as it is when zstd cannot
// shrink it (the lowest mantissa bytes of a learned profile are close to noise:
// tests/README.md, "The store"). The planes are compressed on two threads. Each encoded profile decodes on its
// own (no reference to another iteration).
//
// Layout (little endian): "PAMZ", version u8 = 2, transform u8, width u32, count u64 (doubles),
// then 8 plane records {mode u8 (0 stored, 1 zstd), bytes u64}, then the 8 planes' bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace pam::store {

class CodecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The prediction of a value's bits b[s] from the samples before it in its column
// (b[-1] = b[-2] = 0), all arithmetic modulo 2^64 (bit-exact both ways):
//   Xor:    r = b[s] ^ b[s-1]                (no zigzag)
//   Delta:  r = b[s] - b[s-1]
//   Delta2: r = b[s] - (2 b[s-1] - b[s-2])   (a straight line through the two before)
enum class Transform : std::uint8_t { Xor = 0, Delta = 1, Delta2 = 2 };

struct CodecOptions {
  int level = 1;                           // zstd level, 1..19 (tests/README.md, "The store": why 1)
  Transform transform = Transform::Delta;  // the best of the three at zstd 1 on real blf profiles (same place)
  int threads = 2;                         // planes compressed at once
};

// The encoder with its buffers and zstd contexts kept from one profile to the next: a store that
// commits iteration after iteration touches no fresh memory (on this VM a page fault costs more
// than the compression: tests/README.md, "The store"). Not thread-safe; one per store.
class ProfileEncoder {
 public:
  explicit ProfileEncoder(CodecOptions options = {});
  ~ProfileEncoder();
  ProfileEncoder(const ProfileEncoder&) = delete;
  ProfileEncoder& operator=(const ProfileEncoder&) = delete;
  // The encoded bytes of `count` doubles, `width` per sample (count % width == 0, width >= 1);
  // valid until the next call.
  const std::vector<std::uint8_t>& encode(const double* data, std::size_t count, std::size_t width);

 private:
  CodecOptions o_;
  std::vector<std::uint8_t> planes_, out_;
  void* cctx_[2] = {nullptr, nullptr};  // ZSTD_CCtx, one per thread
};

// The same, once: a new encoder for one profile.
std::vector<std::uint8_t> encode_profile(const double* data, std::size_t count, std::size_t width,
                                         const CodecOptions& options = {});
// Throws CodecError for bytes that are not an encoded profile, whose header declares another count
// than `expected_count` (the lineage's samples x width: checked before anything is allocated, so
// a damaged header cannot ask for 32 GiB), or whose planes do not decode to that count.
std::vector<double> decode_profile(const std::uint8_t* bytes, std::size_t n, std::size_t expected_count);

// The transform alone, for the benchmark's analysis: 8 planes of count bytes each, plane b holding
// byte b of every residual, column-major.
std::vector<std::uint8_t> transform_planes(const double* data, std::size_t count, std::size_t width, Transform t);

}  // namespace pam::store
