#include "util/resend.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace pam::util {
namespace {

// The times a loop that looks every 10 ms sends at, over `seconds`.
std::vector<double> send_times(Resend& r, double seconds) {
  std::vector<double> at;
  for (int i = 0; i * 0.01 <= seconds + 1e-9; ++i)
    if (r.due(i * 0.01)) at.push_back(i * 0.01);
  return at;
}

TEST(Resend, SendsAtOnceThenAfterIntervalsThatDoubleUpToTheCap) {
  Resend r(0.05, 1.0);
  // By hand: 0, then +0.05, +0.1, +0.2, +0.4, +0.8, +1.0, +1.0 ...: 0, 0.05, 0.15, 0.35, 0.75, 1.55, 2.55, 3.55.
  const auto at = send_times(r, 3.6);
  const std::vector<double> expected{0.0, 0.05, 0.15, 0.35, 0.75, 1.55, 2.55, 3.55};
  ASSERT_EQ(at.size(), expected.size());
  for (std::size_t i = 0; i < at.size(); ++i) EXPECT_NEAR(at[i], expected[i], 1e-9) << i;
}

TEST(Resend, TellsHowLongUntilTheNextCopyAndStartsOverForANewRequest) {
  Resend r(0.1, 0.5);
  EXPECT_EQ(r.until_due(3.0), 0.0);  // nothing sent yet: due now
  EXPECT_TRUE(r.due(3.0));
  EXPECT_NEAR(r.until_due(3.04), 0.06, 1e-12);
  EXPECT_FALSE(r.due(3.09));
  EXPECT_TRUE(r.due(3.1));
  EXPECT_NEAR(r.until_due(3.1), 0.2, 1e-12);  // doubled
  EXPECT_TRUE(r.due(3.3));
  EXPECT_TRUE(r.due(3.7));                    // 0.4
  EXPECT_NEAR(r.until_due(3.7), 0.5, 1e-12);  // capped at 0.5, not 0.8
  EXPECT_EQ(r.until_due(9.0), 0.0);
  EXPECT_NEAR(r.wait_for(3.75, 0.1), 0.1, 1e-12);   // 0.45 s until due: the loop's own limit
  EXPECT_NEAR(r.wait_for(4.15, 0.1), 0.05, 1e-12);  // 0.05 s until due
  EXPECT_NEAR(r.wait_for(4.3, 0.1), 0.01, 1e-12);   // overdue: 10 ms, not 0
  r.reset();
  EXPECT_TRUE(r.due(10.0));
  EXPECT_NEAR(r.until_due(10.0), 0.1, 1e-12);  // from `first` again
}

TEST(Resend, ACapBelowTheFirstIntervalIsTheFirstInterval) {
  Resend r(0.5, 0.1);
  EXPECT_TRUE(r.due(0.0));
  EXPECT_FALSE(r.due(0.4));
  EXPECT_TRUE(r.due(0.5));
  EXPECT_NEAR(r.until_due(0.5), 0.5, 1e-12);
}

}  // namespace
}  // namespace pam::util
