// The profile codec: every bit back (NaN payloads, -0, infinities, denormals), the layout's
// header, errors for bytes that are not an encoded profile, and the size of a smooth profile.
#include "store/profile_codec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace pam::store {
namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(ProfileCodec, EveryBitComesBackEvenOfOddValues) {
  std::vector<double> p = {0.0,
                           -0.0,
                           1.5,
                           -2.25,
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::max(),
                           1e-300,
                           3.0};
  std::uint64_t payload = 0x7FF8DEADBEEF0001ULL;  // a NaN with a payload
  double nan;
  std::memcpy(&nan, &payload, 8);
  p.push_back(nan);
  p.push_back(42.0);
  const auto e = encode_profile(p.data(), p.size(), 3);
  EXPECT_TRUE(same_bits(decode_profile(e.data(), e.size(), p.size()), p));
  std::mt19937_64 rng(7);  // random bits: no structure to exploit, still lossless
  std::vector<double> r(3000);
  for (auto& v : r) {
    const std::uint64_t bits = rng();
    std::memcpy(&v, &bits, 8);
  }
  const auto er = encode_profile(r.data(), r.size(), 4);  // width 4
  EXPECT_TRUE(same_bits(decode_profile(er.data(), er.size(), r.size()), r));
}

TEST(ProfileCodec, TheHeaderSaysWidthAndCount) {
  const std::vector<double> p(12, 1.0);
  const auto e = encode_profile(p.data(), p.size(), 4);
  ASSERT_GE(e.size(), 18u + 8 * 9);
  EXPECT_EQ(std::memcmp(e.data(), "PAMZ", 4), 0);
  EXPECT_EQ(e[4], 2);  // version
  EXPECT_EQ(e[5], static_cast<std::uint8_t>(CodecOptions{}.transform));
  EXPECT_EQ(e[6] | e[7] << 8, 4);                                   // width, little endian
  EXPECT_EQ(e[10], 12);                                             // count
  EXPECT_THROW(encode_profile(p.data(), p.size(), 5), CodecError);  // 12 values are not rows of 5
  EXPECT_THROW(encode_profile(p.data(), p.size(), 0), CodecError);
}

TEST(ProfileCodec, BytesThatAreNotAnEncodedProfileAreRefused) {
  const std::vector<double> p(100, 0.25);
  auto e = encode_profile(p.data(), p.size(), 10);
  EXPECT_THROW(decode_profile(e.data(), 10, p.size()), CodecError);            // cut inside the header
  EXPECT_THROW(decode_profile(e.data(), e.size() - 3, p.size()), CodecError);  // cut inside the frame
  auto wrong = e;
  wrong[0] = 'X';
  EXPECT_THROW(decode_profile(wrong.data(), wrong.size(), p.size()), CodecError);
  wrong = e;
  wrong[10] = 90;  // says 90 values: the planes hold 100
  EXPECT_THROW(decode_profile(wrong.data(), wrong.size(), p.size()), CodecError);
  wrong = e;
  wrong[4] = 1;  // the unreleased first layout
  EXPECT_THROW(decode_profile(wrong.data(), wrong.size(), p.size()), CodecError);
  wrong = e;
  wrong[5] = 7;  // no such transform
  EXPECT_THROW(decode_profile(wrong.data(), wrong.size(), p.size()), CodecError);
  wrong = e;
  wrong.push_back(0);  // a byte after the last plane
  EXPECT_THROW(decode_profile(wrong.data(), wrong.size(), p.size()), CodecError);
  EXPECT_THROW(encode_profile(p.data(), p.size(), 10, {0, Transform::Delta2, 2}), CodecError);  // zstd level 0
}

// Issue 26: the count a damaged header declares is compared with the lineage's shape before
// anything is allocated: 2^32 values (32 GiB of planes) is refused at once, and so is a whole,
// valid profile of another shape.
TEST(ProfileCodec, AHeaderIsCheckedAgainstTheLineageBeforeAnythingIsAllocated) {
  const std::vector<double> p(100, 0.25);
  const auto e = encode_profile(p.data(), p.size(), 10);
  EXPECT_TRUE(same_bits(decode_profile(e.data(), e.size(), 100), p));
  try {
    decode_profile(e.data(), e.size(), 120);
    ADD_FAILURE() << "a profile of 100 values taken for one of 120";
  } catch (const CodecError& err) {
    EXPECT_NE(std::string(err.what()).find("declares 100 values, the lineage holds 120"), std::string::npos)
        << err.what();
  }
  auto huge = e;  // width 1, count 2^32
  huge[6] = 1;
  huge[7] = huge[8] = huge[9] = 0;
  for (int i = 10; i < 18; ++i) huge[static_cast<std::size_t>(i)] = 0;
  huge[14] = 1;  // 2^32, little endian
  EXPECT_THROW(decode_profile(huge.data(), huge.size(), 100), CodecError);
  // A frame that declares another size than the header: refused before the planes exist.
  auto frame = e;
  frame[10] = 90;
  EXPECT_THROW(decode_profile(frame.data(), frame.size(), 90), CodecError);
}

// Every transform and thread count gives every bit back, on a profile large enough to be
// compressed on two threads (over 1 MiB), with smooth, constant and noisy columns side by side.
TEST(ProfileCodec, EveryTransformAndThreadCountIsLossless) {
  const std::size_t samples = 5000, width = 40;
  std::vector<double> p(samples * width);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 1e-9);
  for (std::size_t s = 0; s < samples; ++s)
    for (std::size_t c = 0; c < width; ++c)
      p[s * width + c] = c % 4 == 0   ? 0.1 * static_cast<double>(c)
                         : c % 4 == 1 ? std::sin(1e-3 * static_cast<double>(s * c))
                         : c % 4 == 2 ? std::sin(1e-3 * static_cast<double>(s)) + n(rng)
                                      : n(rng) * 1e9;
  for (const Transform t : {Transform::Xor, Transform::Delta, Transform::Delta2})
    for (const int threads : {1, 2}) {
      const auto e = encode_profile(p.data(), p.size(), width, {1, t, threads});
      EXPECT_TRUE(same_bits(decode_profile(e.data(), e.size(), p.size()), p)) << static_cast<int>(t) << " " << threads;
      EXPECT_LT(e.size(), p.size() * 8) << static_cast<int>(t);
    }
}

// What the transform buys, on shapes whose sizes are known by hand: a constant column leaves every
// residual 0 after its first sample (8 planes of zeros: next to nothing); a straight line
// (evenly spaced values of one binade, so their bits are evenly spaced integers) leaves Delta2's
// residuals 0 too; random doubles are not made bigger than their raw size plus the 90-byte header
// (their planes are stored as they are).
TEST(ProfileCodec, ConstantsAndStraightLinesShrinkToAlmostNothingAndNoiseDoesNotGrow) {
  const std::size_t samples = 70000, width = 4;
  std::vector<double> constant(samples * width, 0.375), line(samples * width), random(samples * width);
  for (std::size_t s = 0; s < samples; ++s)
    for (std::size_t c = 0; c < width; ++c) line[s * width + c] = 1.0 + static_cast<double>(s) * 0x1p-20;  // in [1, 2)
  std::mt19937_64 rng(5);
  for (auto& v : random) {
    const std::uint64_t bits = rng();
    std::memcpy(&v, &bits, 8);
  }
  const double raw = static_cast<double>(samples * width * 8);
  const auto ec = encode_profile(constant.data(), constant.size(), width);
  const auto el = encode_profile(line.data(), line.size(), width, {1, Transform::Delta2, 2});
  const auto er = encode_profile(random.data(), random.size(), width);
  EXPECT_LT(static_cast<double>(ec.size()), raw / 500) << ec.size();
  EXPECT_LT(static_cast<double>(el.size()), raw / 500) << el.size();
  EXPECT_LE(static_cast<double>(er.size()), raw + 90) << er.size();
  const auto xl = encode_profile(line.data(), line.size(), width, {1, Transform::Xor, 2});
  EXPECT_GT(xl.size(), 10 * el.size()) << "XOR leaves a line's changing low bits; Delta2 removes them";
  EXPECT_TRUE(same_bits(decode_profile(el.data(), el.size(), line.size()), line));
  EXPECT_TRUE(same_bits(decode_profile(er.data(), er.size(), random.size()), random));
}

}  // namespace
}  // namespace pam::store
