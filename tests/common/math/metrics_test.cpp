// Per-iteration metrics of summary.csv.
#include "math/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace pam::math {
namespace {

MetricsParams params() {
  MetricsParams p;
  p.b_s = 0.25;
  p.mu = 5.0;
  p.settle_time = 2.0;
  return p;
}

MetricsSample sample(double t, double e1, double s, double s_layer, double u, bool clipped) {
  MetricsSample x;
  x.t = t;
  x.e1 = e1;
  x.s = s;
  x.s_layer = s_layer;
  x.u = u;
  x.valve_clipped = clipped;
  return x;
}

// The hand-made sequence:
//   t   e1    s     s_layer  u     clipped
//   0   0.1   0.4   0        1     no
//   1  -0.3   0.2   0.05    -2     yes
//   2   0.2   0.1  -0.1      0.5   no
//   3  -0.1   0.05  0.02     0     yes
IterationMetrics hand_sequence() {
  MetricsAccumulator m(params());
  m.begin(4);
  m.add(sample(0.0, 0.1, 0.4, 0.0, 1.0, false));
  m.add(sample(1.0, -0.3, 0.2, 0.05, -2.0, true));
  m.add(sample(2.0, 0.2, 0.1, -0.1, 0.5, false));
  m.add(sample(3.0, -0.1, 0.05, 0.02, 0.0, true));
  return m.result();
}

TEST(MetricsAccumulator, HandSequenceGivesKnownFigures) {
  const IterationMetrics r = hand_sequence();
  EXPECT_EQ(r.iteration, 4u);
  EXPECT_EQ(r.samples, 4u);
  EXPECT_DOUBLE_EQ(r.J, 0.1);  // max |s_layer|
  EXPECT_DOUBLE_EQ(r.max_abs_e1, 0.3);
  EXPECT_DOUBLE_EQ(r.max_abs_e1_after_settle, 0.2);  // t >= 2: max(0.2, 0.1)
  // rms e1 = sqrt((0.01 + 0.09 + 0.04 + 0.01) / 4) = sqrt(0.0375) = 0.1936491673
  EXPECT_NEAR(r.rms_e1, 0.1936491673, 1e-9);
  EXPECT_DOUBLE_EQ(r.max_abs_u, 2.0);
  // rms u = sqrt((1 + 4 + 0.25 + 0) / 4) = sqrt(1.3125) = 1.1456439237
  EXPECT_NEAR(r.rms_u, 1.1456439237, 1e-9);
  EXPECT_EQ(r.valve_clipped_samples, 2u);
  EXPECT_EQ(r.fault_samples, 0u);
  EXPECT_TRUE(r.constraint_ok);  // 0.1 < 0.25
  // |s| < 0.4 e^{-5t} + 0.25: 0.4 < 0.65, 0.2 < 0.2527, 0.1 < 0.25002, 0.05 < 0.25
  EXPECT_TRUE(r.theorem_bound_ok);
}

TEST(MetricsAccumulator, ConstraintFailsWhenJReachesBs) {
  MetricsAccumulator m(params());
  m.begin(1);
  m.add(sample(0.0, 0.0, 0.1, 0.0, 0.0, false));
  m.add(sample(0.1, 0.0, 0.1, -0.25, 0.0, false));  // |s_layer| = b_s exactly
  const IterationMetrics r = m.result();
  EXPECT_DOUBLE_EQ(r.J, 0.25);
  EXPECT_FALSE(r.constraint_ok);
}

TEST(MetricsAccumulator, TheoremBoundFailsWhenSExceedsTheDecayingEnvelope) {
  MetricsAccumulator m(params());
  m.begin(1);
  m.add(sample(0.0, 0.0, 0.4, 0.0, 0.0, false));
  // at t = 1 the bound is 0.4 e^{-5} + 0.25 = 0.0026952 + 0.25 = 0.2526952 < 0.26
  m.add(sample(1.0, 0.0, -0.26, 0.0, 0.0, false));
  m.add(sample(2.0, 0.0, 0.0, 0.0, 0.0, false));
  EXPECT_FALSE(m.result().theorem_bound_ok);
}

TEST(MetricsAccumulator, TheoremBoundHoldsJustInsideTheEnvelope) {
  MetricsAccumulator m(params());
  m.begin(1);
  m.add(sample(0.0, 0.0, 0.4, 0.0, 0.0, false));
  m.add(sample(1.0, 0.0, 0.2526, 0.0, 0.0, false));  // < 0.2526952
  EXPECT_TRUE(m.result().theorem_bound_ok);
}

TEST(MetricsAccumulator, NanLayerErrorMakesJInfinite) {
  MetricsAccumulator m(params());
  m.begin(1);
  m.add(sample(0.0, 0.0, 0.1, 0.0, 0.0, false));
  m.add(sample(0.1, 0.0, 0.1, std::numeric_limits<double>::quiet_NaN(), 0.0, false));
  m.add(sample(0.2, 0.0, 0.1, 0.01, 0.0, false));
  const IterationMetrics r = m.result();
  EXPECT_TRUE(std::isinf(r.J));
  EXPECT_FALSE(r.constraint_ok);
}

TEST(MetricsAccumulator, NanErrorAndInputCountAsInfiniteMaxima) {
  MetricsAccumulator m(params());
  m.begin(1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m.add(sample(3.0, nan, 0.0, 0.0, nan, false));
  const IterationMetrics r = m.result();
  EXPECT_TRUE(std::isinf(r.max_abs_e1));
  EXPECT_TRUE(std::isinf(r.max_abs_e1_after_settle));
  EXPECT_TRUE(std::isinf(r.max_abs_u));
}

TEST(MetricsAccumulator, CountsFaultSamples) {
  MetricsAccumulator m(params());
  m.begin(1);
  MetricsSample x = sample(0.0, 0.0, 0.0, 0.0, 0.0, false);
  m.add(x);
  x.fault = true;
  m.add(x);
  m.add(x);
  EXPECT_EQ(m.result().fault_samples, 2u);
}

TEST(MetricsAccumulator, BeginResetsEverything) {
  MetricsAccumulator m(params());
  m.begin(1);
  m.add(sample(0.0, 0.9, 0.4, 0.3, 5.0, true));
  m.begin(2);
  m.add(sample(0.0, 0.1, 0.4, 0.0, 1.0, false));
  const IterationMetrics r = m.result();
  EXPECT_EQ(r.iteration, 2u);
  EXPECT_EQ(r.samples, 1u);
  EXPECT_EQ(r.J, 0.0);
  EXPECT_DOUBLE_EQ(r.max_abs_e1, 0.1);
  EXPECT_DOUBLE_EQ(r.rms_u, 1.0);
  EXPECT_EQ(r.valve_clipped_samples, 0u);
  EXPECT_TRUE(r.constraint_ok);
}

TEST(MetricsAccumulator, NothingBeforeSettleTimeGivesZeroAfterSettleMaximum) {
  MetricsAccumulator m(params());
  m.begin(1);
  m.add(sample(0.0, 0.5, 0.0, 0.0, 0.0, false));
  m.add(sample(1.99, 0.7, 0.0, 0.0, 0.0, false));
  EXPECT_EQ(m.result().max_abs_e1_after_settle, 0.0);
  EXPECT_DOUBLE_EQ(m.result().max_abs_e1, 0.7);
}

}  // namespace
}  // namespace pam::math
