// Each sensor fault from readings made by hand: out of range, NaN, a jump, stuck while running
// (not while homing), stale by failed reads and by a sequence counter standing still.
#include "rig/sensor_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pam::rig {
namespace {

Reading at(double angle, std::uint32_t raw, int seq = -1) {
  Reading r;
  r.ok = true;
  r.angle = angle;
  r.raw = raw;
  r.sequence = seq;
  return r;
}

config::GatewaySpec spec() {
  config::GatewaySpec g;
  g.angle_min = -1.0;
  g.angle_max = 1.0;
  g.max_jump = 0.1;
  g.stuck_time = 0.5;
  g.stale_time = 0.1;
  return g;
}

TEST(SensorGuard, GoodReadingsPass) {
  SensorGuard s(spec());
  s.reset(0.0);
  for (int i = 0; i < 100; ++i)
    EXPECT_EQ(s.check(at(0.01 * i / 10.0, static_cast<std::uint32_t>(i), i), 0.005 * i, true), SensorFault::None);
}

TEST(SensorGuard, OutOfRangeNanAndJump) {
  SensorGuard s(spec());
  s.reset(0.0);
  EXPECT_EQ(s.check(at(1.01, 1), 0.0, false), SensorFault::OutOfRange);
  EXPECT_NE(s.what().find("outside"), std::string::npos);
  EXPECT_EQ(s.check(at(std::nan(""), 2), 0.0, false), SensorFault::NotFinite);
  EXPECT_EQ(s.check(at(0.5, 3), 0.0, false), SensorFault::None);
  EXPECT_EQ(s.check(at(0.59, 4), 0.005, false), SensorFault::None);  // 0.09 < 0.1
  EXPECT_EQ(s.check(at(0.70, 5), 0.010, false), SensorFault::Jump);  // 0.11 > 0.1
  EXPECT_NE(s.what().find("jumped"), std::string::npos);
}

TEST(SensorGuard, StuckOnlyWhileRunningAndAfterTheStuckTime) {
  SensorGuard s(spec());
  s.reset(0.0);
  for (int i = 0; i <= 200; ++i)
    EXPECT_EQ(s.check(at(0.3, 7, i), 0.005 * i, false), SensorFault::None);  // 1 s at rest, homing
  s.arm_stuck(1.0);
  EXPECT_EQ(s.check(at(0.3, 7, 201), 1.4, true), SensorFault::None);
  EXPECT_EQ(s.check(at(0.3, 7, 202), 1.501, true), SensorFault::Stuck);
  EXPECT_NE(s.what().find("unchanged"), std::string::npos);
}

TEST(SensorGuard, StaleByFailedReadsOrASequenceCounterStandingStill) {
  SensorGuard a(spec());
  a.reset(0.0);
  EXPECT_EQ(a.check(at(0.3, 1, 1), 0.0, true), SensorFault::None);
  Reading failed;
  EXPECT_EQ(a.check(failed, 0.05, true), SensorFault::None);  // tolerated for stale_time
  EXPECT_EQ(a.check(failed, 0.11, true), SensorFault::Stale);
  SensorGuard b(spec());
  b.reset(0.0);
  EXPECT_EQ(b.check(at(0.3, 1, 9), 0.0, true), SensorFault::None);
  EXPECT_EQ(b.check(at(0.31, 2, 9), 0.05, true), SensorFault::None);
  EXPECT_EQ(b.check(at(0.32, 3, 9), 0.101, true), SensorFault::Stale);
  // No sequence register (-1): only failed reads make it stale.
  SensorGuard c(spec());
  c.reset(0.0);
  for (int i = 0; i < 50; ++i)
    EXPECT_EQ(c.check(at(0.3 + 0.001 * i, static_cast<std::uint32_t>(i)), 0.01 * i, true), SensorFault::None);
}

}  // namespace
}  // namespace pam::rig
