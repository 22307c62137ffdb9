// The register map's scaling, worked by hand: volts <-> counts, counts -> radians for each
// encoding, direction and offset, the modules' "no valid value" codes, and encode/decode round trips.
#include "rig/register_codec.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pam::rig {
namespace {

TEST(RegisterCodec, VoltsToCountsByHand) {
  config::GatewaySpec g;  // 3276.7 counts/V, offset 0: 0-10 V on 0-32767
  EXPECT_EQ(volts_to_counts(0.0, g), 0);
  EXPECT_EQ(volts_to_counts(10.0, g), 32767);
  EXPECT_EQ(volts_to_counts(2.5, g), 8192);  // 8191.75 rounds up
  EXPECT_EQ(volts_to_counts(-1.0, g), 0);    // clamped to the register
  EXPECT_EQ(volts_to_counts(100.0, g), 32767 * 10 > 65535 ? 65535 : 0);
  EXPECT_EQ(volts_to_counts(std::nan(""), g), 0);
  EXPECT_DOUBLE_EQ(counts_to_volts(32767, g), 10.0);
  g.valve_offset_counts = 100;
  EXPECT_EQ(volts_to_counts(1.0, g), 3377);  // 100 + 3276.7 = 3376.7
  EXPECT_NEAR(counts_to_volts(3377, g), 1.0 + 0.3 / 3276.7, 1e-12);
}

TEST(RegisterCodec, Int32AngleByHand) {
  config::GatewaySpec g;  // int32
  g.angle_radians_per_count = 2 * M_PI / 4096;
  const std::uint16_t quarter[2] = {0x0000, 0x0400};  // 1024 counts = pi / 2
  EXPECT_NEAR(decode_angle(quarter, g).angle, M_PI / 2, 1e-12);
  const std::uint16_t minus_one[2] = {0xffff, 0xffff};
  EXPECT_NEAR(decode_angle(minus_one, g).angle, -2 * M_PI / 4096, 1e-15);
  const std::uint16_t invalid[2] = {0x8000, 0x0000};
  EXPECT_TRUE(std::isnan(decode_angle(invalid, g).angle));
  g.angle_direction = -1;
  g.angle_offset = 0.1;
  EXPECT_NEAR(decode_angle(quarter, g).angle, 0.1 - M_PI / 2, 1e-12);
}

TEST(RegisterCodec, SixteenBitAndFloatEncodings) {
  config::GatewaySpec g;
  g.angle_radians_per_count = 2 * M_PI / 4096;
  g.angle_encoding = "int16";
  const std::uint16_t neg[1] = {0xfc00};  // -1024
  EXPECT_NEAR(decode_angle(neg, g).angle, -M_PI / 2, 1e-12);
  const std::uint16_t invalid[1] = {0x8000};
  EXPECT_TRUE(std::isnan(decode_angle(invalid, g).angle));
  g.angle_encoding = "uint16";
  EXPECT_NEAR(decode_angle(neg, g).angle, 64512 * 2 * M_PI / 4096, 1e-9);
  g.angle_encoding = "float32";
  const std::uint16_t one_k[2] = {0x4480, 0x0000};  // 1024.0f
  EXPECT_NEAR(decode_angle(one_k, g).angle, M_PI / 2, 1e-12);
  const std::uint16_t fnan[2] = {0x7fc0, 0x0000};
  EXPECT_TRUE(std::isnan(decode_angle(fnan, g).angle));
}

TEST(RegisterCodec, EncodeDecodeRoundTripWithinHalfACount) {
  for (const char* enc : {"int16", "uint16", "int32", "float32"}) {
    config::GatewaySpec g;
    g.angle_radians_per_count = 2 * M_PI / 4096;
    g.angle_encoding = enc;
    g.angle_offset = std::string(enc) == "uint16" ? -3.0 : 0.0;  // uint16 cannot go negative
    for (double a : {-1.234, -0.5, 0.0, 0.0007, 0.7, 1.9}) {
      std::uint16_t r[2] = {0, 0};
      encode_angle(a, g, r);
      EXPECT_NEAR(decode_angle(r, g).angle, a, 0.5 * g.angle_radians_per_count + 1e-9) << enc << " " << a;
    }
    std::uint16_t r[2] = {0, 0};
    encode_angle(std::nan(""), g, r);
    if (std::string(enc) != "uint16") {
      EXPECT_TRUE(std::isnan(decode_angle(r, g).angle)) << enc;
    }
    EXPECT_EQ(angle_register_count(angle_encoding(g)), std::string(enc).find("16") != std::string::npos ? 1 : 2);
  }
}

}  // namespace
}  // namespace pam::rig
