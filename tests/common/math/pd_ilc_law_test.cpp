// The PD-type ILC baseline with current-iteration feedback.
#include "math/pd_ilc_law.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace pam::math {
namespace {

PdIlcParams gains() {
  PdIlcParams p;
  p.kp = 1.0;
  p.kd = 0.2;
  p.kp_fb = 10.0;
  p.kd_fb = 2.0;
  p.q_cutoff_hz = 0.0;
  p.period = 2e-4;
  p.lambda = 2.0;
  p.mu = 5.0;
  return p;
}

StepInput input(double t, double x1, double x2, double x1d, double x2d) {
  StepInput in;
  in.t = t;
  in.x1 = x1;
  in.x2 = x2;
  in.ref.x1d = x1d;
  in.ref.x2d = x2d;
  return in;
}

TEST(PdIlcLaw, OneStepByHand) {
  PdIlcLaw law(gains());
  EXPECT_EQ(law.profile_width(), 1);
  law.begin_iteration();
  const double prev = 0.7;
  double next = 0.0;
  // e1 = 0.6 - 0.5 = 0.1, e2 = -0.1 - 0.2 = -0.3
  const StepOutput out = law.step(input(0.0, 0.6, -0.1, 0.5, 0.2), &prev, &next);
  EXPECT_NEAR(out.e1, 0.1, 1e-12);
  EXPECT_NEAR(out.e2, -0.3, 1e-12);
  EXPECT_EQ(out.u1, 0.7);  // learned feed-forward = prev[0]
  // u2 = -kp_fb e1 - kd_fb e2 = -10 * 0.1 - 2 * (-0.3) = -1 + 0.6 = -0.4
  EXPECT_NEAR(out.u2, -0.4, 1e-12);
  EXPECT_NEAR(out.u, 0.3, 1e-12);
  // next = u - kp e1 - kd e2 = 0.3 - 0.1 + 0.06 = 0.26
  EXPECT_NEAR(next, 0.26, 1e-12);
  EXPECT_FALSE(out.fault);
}

TEST(PdIlcLaw, ReportsTheDiagnosticLayerErrorWithZeroAtTimeZero) {
  PdIlcLaw law(gains());
  law.begin_iteration();
  const double prev = 0.0;
  double next = 0.0;
  // s = 2 * 0.1 - 0.3 = -0.1: at t = 0 phi = |s(0)| = 0.1 and s_phi = 0
  StepOutput out = law.step(input(0.0, 0.6, -0.1, 0.5, 0.2), &prev, &next);
  EXPECT_NEAR(out.s, -0.1, 1e-12);
  EXPECT_NEAR(out.width, 0.1, 1e-12);
  EXPECT_EQ(out.s_layer, 0.0);
  // t = 0.2: phi = 0.1 e^{-1} = 0.036788; s = -0.1 -> s_phi = -(0.1 - 0.036788) = -0.063212
  out = law.step(input(0.2, 0.6, -0.1, 0.5, 0.2), &prev, &next);
  EXPECT_NEAR(out.width, 0.0367879441, 1e-9);
  EXPECT_NEAR(out.s_layer, -0.0632120559, 1e-9);
}

TEST(PdIlcLaw, NanInputIsAFaultAndCarriesTheProfileOver) {
  PdIlcLaw law(gains());
  law.begin_iteration();
  const double prev = 1.25;
  double next = -99.0;
  const StepOutput out = law.step(input(0.0, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.5, 0.0), &prev, &next);
  EXPECT_TRUE(out.fault);
  EXPECT_EQ(out.u, 0.0);
  EXPECT_EQ(next, prev);
}

TEST(PdIlcLaw, ConstructorRejectsNonPositivePeriod) {
  PdIlcParams p = gains();
  p.period = 0.0;
  EXPECT_THROW(PdIlcLaw law(p), std::invalid_argument);
}

TEST(PdIlcLaw, EndIterationWithoutQFilterLeavesTheProfileUnchanged) {
  PdIlcLaw law(gains());  // q_cutoff_hz = 0
  std::vector<double> profile = {1.0, -1.0, 1.0, -1.0};
  law.end_iteration(profile.data(), profile.size());
  EXPECT_EQ(profile, (std::vector<double>{1.0, -1.0, 1.0, -1.0}));
}

TEST(PdIlcLaw, EndIterationWithQFilterSmoothsTheProfile) {
  PdIlcParams p = gains();
  p.q_cutoff_hz = 100.0;
  p.period = 1e-3;
  PdIlcLaw law(p);
  std::vector<double> profile(200);
  for (std::size_t i = 0; i < profile.size(); ++i) profile[i] = i % 2 == 0 ? 1.0 : -1.0;
  law.end_iteration(profile.data(), profile.size());
  EXPECT_LT(std::abs(profile[100]), 0.1);
}

TEST(ZeroPhaseLowpass, KeepsAConstantSignalConstant) {
  std::vector<double> x(500, 3.25);
  zero_phase_lowpass(x.data(), x.size(), 1, 1.0, 2e-4);
  for (double v : x) EXPECT_NEAR(v, 3.25, 1e-12);
}

TEST(ZeroPhaseLowpass, AttenuatesAnAlternatingSignalByTheSquaredGainAtNyquist) {
  // a = exp(-2 pi 100 * 1e-3) = exp(-0.6283185) = 0.533488; at the Nyquist frequency one pass of
  // y = a y + (1 - a) x has gain (1 - a) / (1 + a) = 0.466512 / 1.533488 = 0.304216, two passes
  // 0.304216^2 = 0.092547. The start transients decay as a^n (a^100 ~ 5e-28).
  std::vector<double> x(401);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = i % 2 == 0 ? 1.0 : -1.0;
  zero_phase_lowpass(x.data(), x.size(), 1, 100.0, 1e-3);
  for (std::size_t i = 150; i < 250; ++i) EXPECT_NEAR(std::abs(x[i]), 0.092547, 1e-5) << i;
  EXPECT_LT(std::abs(x[200]), 0.1);
}

TEST(ZeroPhaseLowpass, HonoursTheStride) {
  // Two interleaved channels: channel 0 constant 2, channel 1 alternating; filtering channel 0
  // leaves channel 1 untouched.
  std::vector<double> x(20);
  for (std::size_t i = 0; i < 10; ++i) {
    x[2 * i] = 2.0;
    x[2 * i + 1] = i % 2 == 0 ? 1.0 : -1.0;
  }
  zero_phase_lowpass(x.data(), 10, 2, 100.0, 1e-3);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_NEAR(x[2 * i], 2.0, 1e-12);
    EXPECT_EQ(x[2 * i + 1], i % 2 == 0 ? 1.0 : -1.0);
  }
}

}  // namespace
}  // namespace pam::math
