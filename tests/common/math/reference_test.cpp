// Desired trajectories: the Section V cosine and tables.
#include "math/reference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace pam::math {
namespace {

TEST(CosineReference, Section5AtTimeZero) {
  const CosineReference r(0.5, 5.0);
  const ReferenceSample s = r.at(0.0);
  // omega = 2 pi / 5 = 1.2566370614; x1d = 0.5, x2d = 0, x1dd = -0.5 omega^2 = -0.7895683521
  EXPECT_NEAR(s.x1d, 0.5, 1e-15);
  EXPECT_NEAR(s.x2d, 0.0, 1e-15);
  EXPECT_NEAR(s.x1dd, -0.7895683521, 1e-9);
}

TEST(CosineReference, Section5AtQuarterPeriod) {
  const CosineReference r(0.5, 5.0);
  const ReferenceSample s = r.at(1.25);
  // omega t = pi / 2: x1d = 0, x2d = -0.5 omega = -0.6283185307, x1dd = 0
  EXPECT_NEAR(s.x1d, 0.0, 1e-12);
  EXPECT_NEAR(s.x2d, -0.6283185307, 1e-9);
  EXPECT_NEAR(s.x1dd, 0.0, 1e-12);
}

TEST(CosineReference, OffsetShiftsTheAngleOnly) {
  const CosineReference r(0.5, 5.0, 0.2);
  const ReferenceSample s = r.at(2.5);
  // omega t = pi: x1d = 0.2 - 0.5 = -0.3, x2d = 0, x1dd = +0.5 omega^2 = 0.7895683521
  EXPECT_NEAR(s.x1d, -0.3, 1e-12);
  EXPECT_NEAR(s.x2d, 0.0, 1e-12);
  EXPECT_NEAR(s.x1dd, 0.7895683521, 1e-9);
}

TEST(CosineReference, RejectsNonPositivePeriod) { EXPECT_THROW(CosineReference(0.5, 0.0), std::invalid_argument); }

TEST(TableReference, InterpolatesGivenColumnsLinearly) {
  const TableReference r({0.0, 1.0, 3.0}, {0.0, 2.0, 0.0}, {1.0, 0.0, -1.0}, {0.0, -2.0, 4.0});
  const ReferenceSample s = r.at(2.0);  // halfway between t = 1 and 3
  EXPECT_NEAR(s.x1d, 1.0, 1e-15);
  EXPECT_NEAR(s.x2d, -0.5, 1e-15);
  EXPECT_NEAR(s.x1dd, 1.0, 1e-15);
  const ReferenceSample q = r.at(0.25);  // a quarter between t = 0 and 1
  EXPECT_NEAR(q.x1d, 0.5, 1e-15);
  EXPECT_NEAR(q.x2d, 0.75, 1e-15);
  EXPECT_NEAR(q.x1dd, -0.5, 1e-15);
  EXPECT_DOUBLE_EQ(r.start_time(), 0.0);
  EXPECT_DOUBLE_EQ(r.end_time(), 3.0);
}

TEST(TableReference, DerivesVelocityAndAccelerationOfAQuadratic) {
  // x = t^2 at t = 0..5. Central differences are exact for a quadratic:
  //   v(1..4) = 2t = 2, 4, 6, 8; one-sided ends v(0) = 1, v(5) = 25 - 16 = 9
  //   a = diff(v): a(2) = (6 - 2)/2 = 2, a(3) = (8 - 4)/2 = 2 (exact away from the ends)
  const TableReference r({0, 1, 2, 3, 4, 5}, {0, 1, 4, 9, 16, 25});
  EXPECT_NEAR(r.at(1.0).x2d, 2.0, 1e-12);
  EXPECT_NEAR(r.at(2.0).x2d, 4.0, 1e-12);
  EXPECT_NEAR(r.at(3.0).x2d, 6.0, 1e-12);
  EXPECT_NEAR(r.at(4.0).x2d, 8.0, 1e-12);
  EXPECT_NEAR(r.at(2.5).x2d, 5.0, 1e-12);  // linear between exact values stays exact
  EXPECT_NEAR(r.at(2.0).x1dd, 2.0, 1e-12);
  EXPECT_NEAR(r.at(2.5).x1dd, 2.0, 1e-12);
  EXPECT_NEAR(r.at(3.0).x1dd, 2.0, 1e-12);
  EXPECT_NEAR(r.at(0.0).x2d, 1.0, 1e-12);  // one-sided at the start
}

TEST(TableReference, HoldsTheEndValuesOutsideTheRange) {
  const TableReference r({0, 1, 2, 3, 4, 5}, {0, 1, 4, 9, 16, 25});
  // v = [1, 2, 4, 6, 8, 9], a = [1, 1.5, 2, 2, 1.5, 1]
  const ReferenceSample before = r.at(-1.0);
  EXPECT_DOUBLE_EQ(before.x1d, 0.0);
  EXPECT_DOUBLE_EQ(before.x2d, 1.0);
  EXPECT_DOUBLE_EQ(before.x1dd, 1.0);
  const ReferenceSample after = r.at(10.0);
  EXPECT_DOUBLE_EQ(after.x1d, 25.0);
  EXPECT_DOUBLE_EQ(after.x2d, 9.0);
  EXPECT_DOUBLE_EQ(after.x1dd, 1.0);
}

TEST(TableReference, RejectsTimesThatDoNotIncrease) {
  EXPECT_THROW(TableReference({0.0, 1.0, 1.0}, {0.0, 1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(TableReference({0.0, 2.0, 1.0}, {0.0, 1.0, 2.0}), std::invalid_argument);
}

TEST(TableReference, RejectsTooFewPointsMismatchedSizesAndNonFiniteValues) {
  EXPECT_THROW(TableReference({0.0}, {0.0}), std::invalid_argument);
  EXPECT_THROW(TableReference({0.0, 1.0}, {0.0}), std::invalid_argument);
  EXPECT_THROW(TableReference({0.0, 1.0}, {0.0, 1.0}, {0.0}), std::invalid_argument);
  EXPECT_THROW(TableReference({0.0, 1.0}, {0.0, std::numeric_limits<double>::quiet_NaN()}), std::invalid_argument);
}

TEST(Differentiate, CentralInsideOneSidedAtTheEnds) {
  // y = [0, 1, 0, 3] at t = [0, 1, 3, 4]:
  //   d0 = (1 - 0)/1 = 1, d1 = (0 - 0)/3 = 0, d2 = (3 - 1)/3 = 0.6667, d3 = (3 - 0)/1 = 3
  const std::vector<double> d = differentiate({0, 1, 3, 4}, {0, 1, 0, 3});
  ASSERT_EQ(d.size(), 4u);
  EXPECT_NEAR(d[0], 1.0, 1e-15);
  EXPECT_NEAR(d[1], 0.0, 1e-15);
  EXPECT_NEAR(d[2], 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(d[3], 3.0, 1e-15);
}

}  // namespace
}  // namespace pam::math
