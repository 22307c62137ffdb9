// Counter-based random numbers.
#include "math/rng.hpp"

#include <gtest/gtest.h>

namespace pam::math {
namespace {

TEST(Uniform01, StaysInHalfOpenUnitInterval) {
  for (std::uint64_t i = 0; i < 10000; ++i) {
    const double u = uniform01(3, 2, RandomStream::Disturbance, i);
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

TEST(Uniform01, IsAPureFunctionOfItsArguments) {
  EXPECT_EQ(uniform01(5, 7, RandomStream::InitialState, 1), uniform01(5, 7, RandomStream::InitialState, 1));
  EXPECT_EQ(uniform01(0, 0, RandomStream::Disturbance, 0), uniform01(0, 0, RandomStream::Disturbance, 0));
}

TEST(Uniform01, DiffersAcrossSeedIterationStreamAndIndex) {
  const double base = uniform01(1, 1, RandomStream::Disturbance, 10);
  EXPECT_NE(base, uniform01(2, 1, RandomStream::Disturbance, 10));
  EXPECT_NE(base, uniform01(1, 2, RandomStream::Disturbance, 10));
  EXPECT_NE(base, uniform01(1, 1, RandomStream::InitialState, 10));
  EXPECT_NE(base, uniform01(1, 1, RandomStream::Disturbance, 11));
}

TEST(Uniform01, MeanOfManyDrawsIsOneHalf) {
  double sum = 0.0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) sum += uniform01(9, 1, RandomStream::Disturbance, static_cast<std::uint64_t>(i));
  EXPECT_NEAR(sum / n, 0.5, 0.01);
}

TEST(Mix64, IsNotTheIdentityAndSpreadsNeighbours) {
  EXPECT_NE(mix64(0), 0u);
  EXPECT_NE(mix64(1), mix64(2));
  // SplitMix64 of 0: the first output of the reference generator seeded with 0.
  EXPECT_EQ(mix64(0), 0xe220a8397b1dcdafULL);
}

}  // namespace
}  // namespace pam::math
