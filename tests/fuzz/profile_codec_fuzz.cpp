// The profile codec (common/store/profile_codec.hpp), what pam-memory reads back from its file
// (issue 26). Two ways in, chosen by the first byte:
//  - bytes as stored: the rest of the input decoded as an encoded profile, against a lineage
//    shape taken from the input (at most 4,096 values). Property: a CodecError, or exactly the
//    expected number of values; never an allocation the shape does not allow (libFuzzer's
//    -malloc_limit_mb, 256 MiB, turns one into a report).
//  - a profile: the rest of the input as doubles, encoded with a width, transform, level and thread
//    count from the input, decoded: every bit back. Then one byte of the encoded bytes changed
//    (place and value from the input): a CodecError or the expected count, as above.
#include <cstdint>
#include <cstring>
#include <vector>

#include "fuzz/fuzz_support.hpp"
#include "store/profile_codec.hpp"

using pam::store::CodecError;
using pam::store::CodecOptions;
using pam::store::decode_profile;
using pam::store::encode_profile;
using pam::store::Transform;

namespace {

// Decodes and checks the one property every input must keep.
void decode_checked(const std::vector<std::uint8_t>& bytes, std::size_t expected) {
  try {
    const std::vector<double> d = decode_profile(bytes.data(), bytes.size(), expected);
    PAM_FUZZ_CHECK(d.size() == expected);
  } catch (const CodecError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pam::fuzz::Input in(data, size);
  if (in.boolean()) {
    const std::size_t expected = in.in<std::size_t>(0, 4096);
    const std::vector<std::uint8_t> stored = in.provider().ConsumeRemainingBytes<std::uint8_t>();
    decode_checked(stored, expected);
    return 0;
  }
  const std::size_t width = in.in<std::size_t>(1, 8);
  CodecOptions o;
  o.transform = static_cast<Transform>(in.in<int>(0, 2));
  o.level = in.in<int>(1, 3);
  o.threads = in.in<int>(1, 2);
  const std::size_t at = in.integral<std::uint16_t>();
  const std::uint8_t value = in.byte();
  const std::vector<std::uint8_t> raw = in.provider().ConsumeRemainingBytes<std::uint8_t>();
  std::vector<double> p(raw.size() / 8 / width * width);
  if (p.empty()) return 0;
  std::memcpy(p.data(), raw.data(), p.size() * 8);
  const std::vector<std::uint8_t> e = encode_profile(p.data(), p.size(), width, o);
  const std::vector<double> back = decode_profile(e.data(), e.size(), p.size());
  PAM_FUZZ_CHECK(back.size() == p.size());
  PAM_FUZZ_CHECK(std::memcmp(back.data(), p.data(), p.size() * 8) == 0);
  std::vector<std::uint8_t> damaged = e;
  damaged[at % damaged.size()] ^= value;
  decode_checked(damaged, p.size());
  return 0;
}
