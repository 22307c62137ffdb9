// Tracking errors, boundary layers (12)-(13) and barrier terms (15).
#include "math/filtering_error.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pam::math {
namespace {

TEST(TrackingError, ErrorsAndFilteringErrorByHand) {
  ReferenceSample r;
  r.x1d = 0.5;
  r.x2d = -0.2;
  r.x1dd = 3.0;  // does not enter e1, e2, s
  const TrackingError e = tracking_error(0.7, 0.1, r, 2.0);
  EXPECT_NEAR(e.e1, 0.2, 1e-15);             // 0.7 - 0.5
  EXPECT_NEAR(e.e2, 0.3, 1e-15);             // 0.1 - (-0.2)  (ERRATA: x2 - x2d)
  EXPECT_NEAR(e.s, 2.0 * 0.2 + 0.3, 1e-15);  // lambda e1 + e2 = 0.7
}

TEST(LayerError, ZeroInsideTheLayer) {
  EXPECT_EQ(layer_error(0.05, 0.1), 0.0);
  EXPECT_EQ(layer_error(-0.1, 0.1), 0.0);  // on the edge
}

TEST(LayerError, OutsideTheLayerIsDistanceToItWithSign) {
  EXPECT_NEAR(layer_error(0.3, 0.1), 0.2, 1e-15);    // |s| - phi
  EXPECT_NEAR(layer_error(-0.3, 0.1), -0.2, 1e-15);  // -(|s| - phi)
}

TEST(LayerError, VanishedLayerGivesS) {
  EXPECT_EQ(layer_error(0.3, 0.0), 0.3);
  EXPECT_EQ(layer_error(0.0, 0.0), 0.0);
}

TEST(LayerError, IsZeroAtTimeZeroWhenLayerIsAbsS0) {
  for (double s0 : {0.73, -0.41, 1e-9, 0.0, 12.5}) EXPECT_EQ(layer_error(s0, std::abs(s0)), 0.0) << s0;
}

TEST(BoundaryWidth, DecaysExponentially) {
  EXPECT_DOUBLE_EQ(boundary_width(0.4, 5.0, 0.0), 0.4);
  // 0.4 e^{-5 * 0.2} = 0.4 e^{-1} = 0.4 * 0.3678794412 = 0.1471517765
  EXPECT_NEAR(boundary_width(0.4, 5.0, 0.2), 0.1471517765, 1e-10);
  // halves every ln 2 / mu
  EXPECT_NEAR(boundary_width(0.4, 5.0, std::log(2.0) / 5.0), 0.2, 1e-15);
}

TEST(BarrierTerms, ByHandAtSphi0p1AndBs0p25) {
  const BarrierTerms b = barrier_terms(0.1, 0.25);
  EXPECT_NEAR(b.varpi1, 0.0725, 1e-15);  // 0.0625 + 0.01
  EXPECT_NEAR(b.varpi2, 0.0525, 1e-15);  // 0.0625 - 0.01
  // V = 0.01 / (2 * 0.0525^2) = 0.01 / 0.0055125 = 1.814058957
  EXPECT_NEAR(b.V, 0.01 / (2.0 * 0.0525 * 0.0525), 1e-12);
  EXPECT_NEAR(b.V, 1.814058957, 1e-8);
}

TEST(BarrierTerms, ZeroErrorGivesZeroEnergy) {
  const BarrierTerms b = barrier_terms(0.0, 0.25);
  EXPECT_DOUBLE_EQ(b.varpi1, 0.0625);
  EXPECT_DOUBLE_EQ(b.varpi2, 0.0625);
  EXPECT_EQ(b.V, 0.0);
}

TEST(BarrierTerms, Varpi2IsNegativePastTheBarrier) {
  const BarrierTerms b = barrier_terms(0.3, 0.25);
  EXPECT_NEAR(b.varpi2, 0.0625 - 0.09, 1e-15);  // -0.0275
  EXPECT_LT(b.varpi2, 0.0);
}

}  // namespace
}  // namespace pam::math
