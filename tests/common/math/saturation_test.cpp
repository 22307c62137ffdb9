// Saturation functions of Section III.
#include "math/saturation_vector.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

namespace pam::math {
namespace {

TEST(Saturation, ScalarInsideRangeIsUnchanged) {
  EXPECT_DOUBLE_EQ(sat(0.3, -1.0, 1.0), 0.3);
  EXPECT_DOUBLE_EQ(sat(-1.0, -1.0, 1.0), -1.0);  // on the bound
}

TEST(Saturation, ScalarBelowRangeGivesLowerBound) { EXPECT_DOUBLE_EQ(sat(-7.5, -2.0, 3.0), -2.0); }

TEST(Saturation, ScalarAboveRangeGivesUpperBound) { EXPECT_DOUBLE_EQ(sat(4.0, -2.0, 3.0), 3.0); }

TEST(Saturation, VectorIsClampedElementWise) {
  Eigen::VectorXd x(4);
  x << -3.0, -0.5, 0.25, 9.0;
  Eigen::VectorXd out = Eigen::VectorXd::Zero(4);
  sat(x, -1.0, 1.0, out);
  EXPECT_DOUBLE_EQ(out[0], -1.0);
  EXPECT_DOUBLE_EQ(out[1], -0.5);
  EXPECT_DOUBLE_EQ(out[2], 0.25);
  EXPECT_DOUBLE_EQ(out[3], 1.0);
}

TEST(Saturation, SignOfPositiveNegativeAndZero) {
  EXPECT_EQ(sign(2.0), 1.0);
  EXPECT_EQ(sign(-0.1), -1.0);
  EXPECT_EQ(sign(0.0), 0.0);
}

TEST(SaturationRatio, ZeroWidthGivesSignOfS) {
  EXPECT_EQ(sat_ratio(0.3, 0.0), 1.0);
  EXPECT_EQ(sat_ratio(-0.3, 0.0), -1.0);
}

TEST(SaturationRatio, ZeroOverZeroIsZero) { EXPECT_EQ(sat_ratio(0.0, 0.0), 0.0); }

TEST(SaturationRatio, InsideLayerIsTheRatio) {
  // 0.05 / 0.1 = 0.5
  EXPECT_NEAR(sat_ratio(0.05, 0.1), 0.5, 1e-15);
}

TEST(SaturationRatio, OutsideLayerIsClampedToPlusMinusOne) {
  EXPECT_EQ(sat_ratio(0.5, 0.1), 1.0);
  EXPECT_EQ(sat_ratio(-0.5, 0.1), -1.0);
}

}  // namespace
}  // namespace pam::math
