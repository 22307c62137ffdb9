// Which samples the live page gets: stride = ceil(samples / points), worked by hand, and the
// promise "at most `points` points per chart per iteration" over a range of sizes.
#include "services/monitor/decimator.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace pam::services {
namespace {

TEST(Decimator, SectionFiveIterationGivesEvery140thSample) {
  const Decimator d(70000, 500);  // 7 s at 0.1 ms
  EXPECT_EQ(d.stride(), 140u);
  EXPECT_EQ(d.points_for(70000), 500u);
  EXPECT_TRUE(d.keep(0));
  EXPECT_TRUE(d.keep(140));
  EXPECT_TRUE(d.keep(69860));
  EXPECT_FALSE(d.keep(139));
  EXPECT_FALSE(d.keep(69999));
}

TEST(Decimator, HandWorkedSizes) {
  EXPECT_EQ(Decimator(5000, 500).stride(), 10u);
  const Decimator odd(1001, 500);  // 1001 / 500 = 2.002 -> 3
  EXPECT_EQ(odd.stride(), 3u);
  EXPECT_EQ(odd.points_for(1001), 334u);  // samples 0, 3, ..., 999
  const Decimator small(100, 500);        // fewer samples than points: all of them
  EXPECT_EQ(small.stride(), 1u);
  EXPECT_EQ(small.points_for(100), 100u);
  EXPECT_EQ(Decimator(0, 500).stride(), 1u);
}

TEST(Decimator, NeverMorePointsThanAskedAndTheSmallestStrideThatKeepsThePromise) {
  for (const std::uint64_t points : {1u, 7u, 10u, 500u}) {
    for (std::uint64_t samples = 1; samples <= 3000; ++samples) {
      const Decimator d(samples, points);
      std::uint64_t kept = 0;
      for (std::uint64_t k = 0; k < samples; ++k) kept += d.keep(k) ? 1 : 0;
      ASSERT_EQ(kept, d.points_for(samples)) << samples << " samples, " << points << " points";
      ASSERT_LE(kept, points) << samples << " samples, " << points << " points";
      if (d.stride() > 1) {  // one less would give too many points
        ASSERT_GT((samples + d.stride() - 2) / (d.stride() - 1), points)
            << "stride " << d.stride() << " is not the smallest";
      }
    }
  }
}

TEST(Decimator, RefusesZeroPoints) {
  try {
    Decimator(100, 0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "live page: points per chart must be at least 1");
  }
}

}  // namespace
}  // namespace pam::services
