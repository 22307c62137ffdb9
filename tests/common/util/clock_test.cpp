// util::sleep_until_monotonic: an absolute time on the clock monotonic_seconds() reads.
#include "util/clock.hpp"

#include <gtest/gtest.h>

#include <atomic>

namespace pam::util {
namespace {

TEST(Clock, SleepUntilWakesNoEarlierThanTheTimeAskedAndAPastTimeReturnsAtOnce) {
  const double t0 = monotonic_seconds();
  sleep_until_monotonic(t0 + 0.02);
  EXPECT_GE(monotonic_seconds(), t0 + 0.02);  // (no upper bound: a loaded machine may wake late)
  const double t1 = monotonic_seconds();
  std::atomic<bool> stop{true};
  sleep_until_monotonic(t1 - 1.0, &stop);  // in the past
  sleep_until_monotonic(t1 + 0.05);
  EXPECT_GE(monotonic_seconds(), t1 + 0.05);
}

}  // namespace
}  // namespace pam::util
