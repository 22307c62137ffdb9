// The gateway's velocity estimator: a hand-worked step, exact ramp tracking, NaN handling, and lag
// and noise against the simulated plant read through a quantised, noisy angle sensor.
#include "math/velocity_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "math/pam_plant.hpp"
#include "math/reference.hpp"
#include "math/rng.hpp"

namespace pam::math {
namespace {

TEST(AlphaBetaEstimator, GainsAndOneStepMatchAHandComputation) {
  // omega = 100 rad/s, Ts = 1 ms: theta = exp(-0.1) = 0.904837418, alpha = 1 - theta^2 = 0.181269247,
  // beta = (1 - theta)^2 = 0.009055917.
  AlphaBetaEstimator f(100.0, 0.001);
  EXPECT_NEAR(f.alpha(), 0.181269247, 1e-9);
  EXPECT_NEAR(f.beta(), 0.009055917, 1e-9);
  f.reset(0.0);
  // z = 0.001: prediction 0, residual 0.001 -> x1 = alpha * 0.001, x2 = beta / Ts * 0.001 = beta.
  const auto e = f.update(0.001);
  EXPECT_NEAR(e.x1, 0.000181269247, 1e-12);
  EXPECT_NEAR(e.x2, 0.009055917, 1e-9);
}

TEST(AlphaBetaEstimator, TracksARampWithoutLag) {
  AlphaBetaEstimator f(50.0, 0.001);
  f.reset(0.2);
  VelocityEstimate e;
  for (int k = 0; k <= 2000; ++k) e = f.update(0.2 + 0.3 * 0.001 * k);
  EXPECT_NEAR(e.x2, 0.3, 1e-9);
  EXPECT_NEAR(e.x1, 0.2 + 0.3 * 2.0, 1e-9);
}

TEST(AlphaBetaEstimator, SkipsANonFiniteMeasurementAndPredicts) {
  AlphaBetaEstimator f(50.0, 0.001);
  f.reset(0.0);
  for (int k = 0; k <= 2000; ++k) f.update(0.3 * 0.001 * k);
  const VelocityEstimate before = f.estimate();
  const VelocityEstimate after = f.update(std::nan(""));
  EXPECT_EQ(f.skipped(), 1u);
  EXPECT_DOUBLE_EQ(after.x2, before.x2);
  EXPECT_DOUBLE_EQ(after.x1, before.x1 + 0.001 * before.x2);
  EXPECT_TRUE(std::isfinite(f.update(0.3 * 0.001 * 2002).x2));
}

TEST(AlphaBetaEstimator, ALateReadingIsNoVelocitySpikeWhenItsIntervalIsGiven) {
  // A ramp of 0.5 rad/s read every 5 ms, then one reading 15 ms late (a stalled tick), then two
  // at the same instant (the catch-up). With the interval the estimate stays 0.5 (exact: the
  // prediction x1 + dt x2 is the ramp); the fixed-period update sees a 2 rad/s step residual.
  AlphaBetaEstimator timed(300.0, 0.005), fixed(300.0, 0.005);
  timed.reset(0.0);
  fixed.reset(0.0);
  double t = 0.0;
  for (int k = 1; k <= 400; ++k) {
    t += 0.005;
    timed.update(0.5 * t, 0.005);
    fixed.update(0.5 * t);
  }
  EXPECT_NEAR(timed.estimate().x2, 0.5, 1e-9);
  t += 0.015;
  timed.update(0.5 * t, 0.015);
  fixed.update(0.5 * t);
  EXPECT_NEAR(timed.estimate().x2, 0.5, 1e-9);
  EXPECT_GT(fixed.estimate().x2, 0.5 + 0.1);  // beta / Ts * (0.01 rad) = 0.3 rad/s too much
  timed.update(0.5 * t, 0.0);                 // the same instant again: ignored
  EXPECT_NEAR(timed.estimate().x2, 0.5, 1e-9);
}

TEST(AlphaBetaEstimator, RefusesBadParameters) {
  EXPECT_THROW(AlphaBetaEstimator(0.0, 0.001), std::invalid_argument);
  EXPECT_THROW(AlphaBetaEstimator(50.0, -1.0), std::invalid_argument);
}

// The simulated joint, held on the Section V cosine by a PD loop at 1 kHz, read through a 12-bit
// per revolution encoder (2 pi / 4096 = 1.53 mrad steps) with +-0.5 mrad uniform noise.
// By hand: for omega Ts << 1 the filter is x' = v + 2 omega (z - x), v' = omega^2 (z - x), so
// v_est / v = omega^2 / (s + omega)^2: a low-frequency delay of 2 / omega (20 ms at 100 rad/s,
// 10 ms at 200 rad/s). The test measures the delay that best aligns the estimate with the true
// velocity and the noise left once aligned, and compares with differencing the encoder.
struct Trace {
  std::vector<double> truth, est, naive;
};

Trace run_through_sensor(double omega) {
  const double ts = 0.001, q = 2.0 * M_PI / 4096.0;
  PlantParams p;
  PamPlant plant(p);
  plant.reset(1, 1);
  const CosineReference ref(0.5, 5.0);
  AlphaBetaEstimator f(omega, ts);
  Trace tr;
  double prev_z = 0.0;
  for (int k = 0; k < 7000; ++k) {
    const double t = k * ts;
    const PlantState x = plant.state();
    const double noise = (uniform01(7, 1, RandomStream::Disturbance, static_cast<std::uint64_t>(k)) - 0.5) * 1e-3;
    const double z = std::round((x.x1 + noise) / q) * q;
    if (k == 0) {
      f.reset(z);
      prev_z = z;
    }
    tr.truth.push_back(x.x2);
    tr.est.push_back(f.update(z).x2);
    tr.naive.push_back((z - prev_z) / ts);
    prev_z = z;
    const ReferenceSample r = ref.at(t);
    const double u = -10.0 * (x.x1 - r.x1d) - 2.0 * (x.x2 - r.x2d);  // feedback on the true state
    const ValveVoltages v = valve_map(u, p.pam, p.valves);
    plant.step(v.u_l, v.u_r, ts, static_cast<std::uint64_t>(k));
  }
  return tr;
}

// RMS of a[k] - truth[k - delay] after the first second.
double rms(const Trace& tr, const std::vector<double>& a, int delay) {
  double s = 0.0;
  int n = 0;
  for (int k = 1000; k < 7000; ++k, ++n)
    s += std::pow(a[static_cast<std::size_t>(k)] - tr.truth[static_cast<std::size_t>(k - delay)], 2);
  return std::sqrt(s / n);
}

TEST(AlphaBetaEstimator, LagIsTwoOverOmegaAndNoiseIsFarBelowDifferencingAQuantisedNoisySensor) {
  for (double omega : {100.0, 200.0}) {
    const Trace tr = run_through_sensor(omega);
    int best = 0;
    for (int d = 1; d <= 100; ++d)
      if (rms(tr, tr.est, d) < rms(tr, tr.est, best)) best = d;
    const double aligned = rms(tr, tr.est, best), naive = rms(tr, tr.naive, 0);
    std::printf(
        "omega %.0f rad/s: lag %d ms (2/omega = %.0f ms), rms error once aligned %.4f rad/s, "
        "unaligned %.4f; differencing the encoder %.3f rad/s\n",
        omega, best, 2000.0 / omega, aligned, rms(tr, tr.est, 0), naive);
    EXPECT_NEAR(best, 2000.0 / omega, 0.25 * 2000.0 / omega);
    EXPECT_LT(aligned, 0.1 * naive);
  }
}

}  // namespace
}  // namespace pam::math
