// pam::store profile codec: a learned profile (samples x width doubles, row by row as the laws
// keep it) stored in a fraction of its 8 bytes per value, losslessly: decode(encode(p)) has the
// bits of p, every one (NaN payloads and -0 included), so what the next iteration loads is what
// was committed (the distributed run stays byte-identical to pam-sim).
//
// The transform suits smooth profiles: column by column (a column is one parameter along the
// iteration, which changes little from one sample to the next), each value's 64 bits XOR the
// previous sample's of the same column (close values leave the sign, exponent and high mantissa
// bits zero), then the 8 bytes of every value split into 8 planes (all lowest bytes, ..., all
// highest bytes) so that the zero bytes line up; zstd then compresses the planes. Each encoded
// profile decodes on its own (no reference to another iteration).
//
// Layout: "PAMZ" (4 bytes), version u8 = 1, width u32, count u64 (doubles), then one zstd frame.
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

// `count` doubles, `width` per sample (count % width == 0, width >= 1). zstd `level` 1..19.
std::vector<std::uint8_t> encode_profile(const double* data, std::size_t count, std::size_t width, int level = 3);
// Throws CodecError for bytes that are not an encoded profile, or whose frame does not decode to
// the count it declares.
std::vector<double> decode_profile(const std::uint8_t* bytes, std::size_t n);

}  // namespace pam::store
