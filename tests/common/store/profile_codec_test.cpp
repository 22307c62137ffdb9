// The profile codec: every bit back (NaN payloads, -0, infinities, denormals), the layout's
// header, errors for bytes that are not an encoded profile, and the size of a smooth profile.
#include "store/profile_codec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace pam::store {
namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(ProfileCodec, EveryBitComesBackEvenOfOddValues) {
  std::vector<double> p = {0.0, -0.0, 1.5, -2.25, std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::max(), 1e-300, 3.0};
  std::uint64_t payload = 0x7FF8DEADBEEF0001ULL;  // a NaN with a payload
  double nan;
  std::memcpy(&nan, &payload, 8);
  p.push_back(nan);
  p.push_back(42.0);
  const auto e = encode_profile(p.data(), p.size(), 3);
  EXPECT_TRUE(same_bits(decode_profile(e.data(), e.size()), p));
  std::mt19937_64 rng(7);  // random bits: no structure to exploit, still lossless
  std::vector<double> r(3000);
  for (auto& v : r) {
    const std::uint64_t bits = rng();
    std::memcpy(&v, &bits, 8);
  }
  const auto er = encode_profile(r.data(), r.size(), 4);  // width 4
  EXPECT_TRUE(same_bits(decode_profile(er.data(), er.size()), r));
}

TEST(ProfileCodec, TheHeaderSaysWidthAndCount) {
  const std::vector<double> p(12, 1.0);
  const auto e = encode_profile(p.data(), p.size(), 4);
  ASSERT_GE(e.size(), 17u);
  EXPECT_EQ(std::memcmp(e.data(), "PAMZ", 4), 0);
  EXPECT_EQ(e[4], 1);                                // version
  EXPECT_EQ(e[5] | e[6] << 8, 4);                    // width, little endian
  EXPECT_EQ(e[9], 12);                               // count
  EXPECT_THROW(encode_profile(p.data(), p.size(), 5), CodecError);  // 12 values are not rows of 5
  EXPECT_THROW(encode_profile(p.data(), p.size(), 0), CodecError);
}

TEST(ProfileCodec, BytesThatAreNotAnEncodedProfileAreRefused) {
  const std::vector<double> p(100, 0.25);
  auto e = encode_profile(p.data(), p.size(), 10);
  EXPECT_THROW(decode_profile(e.data(), 10), CodecError);  // cut inside the header
  EXPECT_THROW(decode_profile(e.data(), e.size() - 3), CodecError);  // cut inside the frame
  auto wrong = e;
  wrong[0] = 'X';
  EXPECT_THROW(decode_profile(wrong.data(), wrong.size()), CodecError);
  wrong = e;
  wrong[9] = 99;  // says 99 values: the frame holds 100
  EXPECT_THROW(decode_profile(wrong.data(), wrong.size()), CodecError);
  wrong = e;
  wrong[4] = 2;
  EXPECT_THROW(decode_profile(wrong.data(), wrong.size()), CodecError);
}

// A smooth profile like a learned one (slow sines with a little noise in the last bits) of the
// size of one blf iteration at 0.1 ms (7 s: 70,000 x 55): at most a third of its raw size.
TEST(ProfileCodec, ASmoothProfileTakesAThirdOfItsRawSizeAtMost) {
  const std::size_t samples = 70000, width = 55;
  std::vector<double> p(samples * width);
  for (std::size_t s = 0; s < samples; ++s)
    for (std::size_t c = 0; c < width; ++c)
      p[s * width + c] = 0.3 * std::sin(1e-4 * static_cast<double>(s) * (1.0 + 0.1 * static_cast<double>(c))) +
                         0.01 * static_cast<double>(c);
  const auto e = encode_profile(p.data(), p.size(), width);
  const double raw = static_cast<double>(p.size() * 8);
  EXPECT_LT(static_cast<double>(e.size()), raw / 3) << e.size() << " bytes of " << raw;
  EXPECT_TRUE(same_bits(decode_profile(e.data(), e.size()), p));
}

}  // namespace
}  // namespace pam::store
