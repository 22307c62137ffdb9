// One step of the adaptive fuzzy ILC laws (22)-(28), (59)-(65), (66)-(72), by hand.
//
// Every case uses ONE fuzzy set per input, so the fuzzy basis is phi = [1] (one rule) and the
// profile per sample is [w0, w1, w2, w3, theta, rho, varrho] (7 doubles).
// (Over 15 KB: each equation of the three adaptive laws checked against a case worked by hand.)
#include "math/adaptive_ilc_law.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "math/law_factory.hpp"

namespace pam::math {
namespace {

constexpr int kWidth = 7;
using Profile = std::array<double, kWidth>;

AdaptiveLawParams one_rule_params() {
  AdaptiveLawParams p;
  p.lambda = 2.0;
  p.mu = 5.0;
  p.gamma1 = 5.0;
  p.gamma2 = 1.0;
  p.gamma3 = 1.0;
  p.gamma4 = 0.01;
  p.gamma5 = 0.01;
  p.b_s = 0.5;
  p.eta = 0.15;
  p.u_o = 2.5;
  p.w_min = -5.0;
  p.w_max = 5.0;
  p.theta_min = -5.0;
  p.theta_max = 5.0;
  p.rho_max = 0.1;
  p.varrho_max = 0.1;
  p.fuzzy = {{{0.0}, 1.0}, {{0.0}, 1.0}};
  p.safeguard = SafeguardMode::Off;
  p.kappa = 1.0;
  p.g1_max = 4.0;
  p.period = 2e-4;
  return p;
}

// The sample used by every hand computation:
//   x1 = 0.5, x2 = 0.1, x1d = 0.45, x2d = 0, x1dd = -0.2
//   e1 = 0.05, e2 = 0.1, s = lambda e1 + e2 = 0.2
StepInput sample_at(double t) {
  StepInput in;
  in.t = t;
  in.x1 = 0.5;
  in.x2 = 0.1;
  in.ref.x1d = 0.45;
  in.ref.x2d = 0.0;
  in.ref.x1dd = -0.2;
  return in;
}

// The stored profile of iteration k-1 at this sample.
constexpr Profile kPrev = {0.1, -0.2, 0.3, 0.05, 0.2, 0.01, 0.02};

// The time at which phi = |s(0)| e^{-5 t} = 0.2 e^{-5 t} has halved to 0.1.
const double kHalfLife = std::log(2.0) / 5.0;

// First step at t = 0 records |s(0)| = 0.2, then the hand-computed step at t = ln2/5 where
// phi = 0.1 and s = 0.2 > phi, so s_phi = 0.2 - 0.1 = 0.1 and sat(s/phi) = 1.
StepOutput second_step(AdaptiveIlcLaw& law, Profile& next) {
  law.begin_iteration();
  Profile scratch{};
  const StepOutput first = law.step(sample_at(0.0), kPrev.data(), scratch.data());
  EXPECT_EQ(first.s_layer, 0.0);
  return law.step(sample_at(kHalfLife), kPrev.data(), next.data());
}

TEST(AdaptiveIlcLaw, ProfileHoldsW4ThetaPerRuleRhoVarrho) {
  AdaptiveIlcLaw one(AdaptiveVariant::Barrier, one_rule_params());
  EXPECT_EQ(one.rule_count(), 1);
  EXPECT_EQ(one.profile_width(), 7);  // 4 + 1 + 2
  AdaptiveLawParams p = one_rule_params();
  p.fuzzy = {section5_fuzzy_sets(), section5_fuzzy_sets()};
  AdaptiveIlcLaw section5(AdaptiveVariant::Barrier, p);
  EXPECT_EQ(section5.profile_width(), 4 + 49 + 2);
}

TEST(AdaptiveIlcLaw, NamesFollowTheVariant) {
  EXPECT_STREQ(AdaptiveIlcLaw(AdaptiveVariant::Barrier, one_rule_params()).name(), "blf");
  EXPECT_STREQ(AdaptiveIlcLaw(AdaptiveVariant::Unconstrained, one_rule_params()).name(), "unconstrained");
  EXPECT_STREQ(AdaptiveIlcLaw(AdaptiveVariant::FixedLayer, one_rule_params()).name(), "fixed-layer");
}

TEST(AdaptiveIlcLaw, ConstructorRejectsAFuzzySystemWithoutTwoInputs) {
  AdaptiveLawParams p = one_rule_params();
  p.fuzzy = {{{0.0}, 1.0}};
  EXPECT_THROW(AdaptiveIlcLaw(AdaptiveVariant::Barrier, p), std::invalid_argument);
}

TEST(AdaptiveIlcLaw, BarrierStepMatchesHandComputation) {
  AdaptiveIlcLaw law(AdaptiveVariant::Barrier, one_rule_params());
  Profile next{};
  const StepOutput out = second_step(law, next);
  // e1 = 0.05, e2 = 0.1, s = 0.2, phi = 0.1, s_phi = 0.1
  EXPECT_NEAR(out.e1, 0.05, 1e-12);
  EXPECT_NEAR(out.e2, 0.1, 1e-12);
  EXPECT_NEAR(out.s, 0.2, 1e-12);
  EXPECT_NEAR(out.width, 0.1, 1e-12);
  EXPECT_NEAR(out.s_layer, 0.1, 1e-12);
  // b_s = 0.5: varpi1 = 0.25 + 0.01 = 0.26, varpi2 = 0.25 - 0.01 = 0.24,
  // F = varpi1 / varpi2^3 = 0.26 / 0.013824 = 18.80787037
  const double F = 0.26 / (0.24 * 0.24 * 0.24);
  EXPECT_NEAR(law.last_learning_factor(), 18.80787037, 1e-7);
  // xi = [lambda e2 - x1dd, u_o x1, x2, s_phi - s] = [0.4, 1.25, 0.1, -0.1]
  // (25): w = w_prev + F gamma2 s_phi xi = w_prev + 1.880787037 xi
  EXPECT_NEAR(next[0], 0.1 + 0.1 * F * 0.4, 1e-9);    // 0.852314815
  EXPECT_NEAR(next[1], -0.2 + 0.1 * F * 1.25, 1e-9);  // 2.150983796
  EXPECT_NEAR(next[2], 0.3 + 0.1 * F * 0.1, 1e-9);    // 0.488078704
  EXPECT_NEAR(next[3], 0.05 - 0.1 * F * 0.1, 1e-9);   // -0.138078704
  EXPECT_NEAR(next[0], 0.852314815, 1e-8);
  EXPECT_NEAR(next[1], 2.150983796, 1e-8);
  // (26): theta = 0.2 + F gamma3 s_phi * 1 = 2.080787037
  EXPECT_NEAR(next[4], 2.080787037, 1e-8);
  // (23) with w_k, theta_k of this sample:
  //   w_k.xi = w_prev.xi + 0.1 F |xi|^2 = -0.185 + 0.1 F 1.7425
  //   u1 = -gamma1 varpi2 s_phi - w_k.xi - theta_k
  //      = -5 * 0.24 * 0.1 + 0.185 - 0.17425 F - 0.2 - 0.1 F = -0.135 - 0.27425 F = -5.293058449
  EXPECT_NEAR(out.u1, -0.135 - 0.27425 * F, 1e-9);
  EXPECT_NEAR(out.u1, -5.293058449, 1e-8);
  // (27): rho = 0.01 + F gamma4 |s_phi| x1^2 |u1| = 0.01 + F * 0.01 * 0.1 * 0.25 * 5.293058449
  //           = 0.034887789
  EXPECT_NEAR(next[5], 0.034887789, 1e-8);
  // (28): varrho = 0.02 + F gamma5 |s_phi| = 0.02 + F * 0.001 = 0.038807870
  EXPECT_NEAR(next[6], 0.038807870, 1e-8);
  // (24), varpi2 > 0, sat(s/phi) = 1: u2 = -(rho x1^2 |u1| + varrho)
  //      = -(0.034887789 * 0.25 * 5.293058449 + 0.038807870) = -0.084973647
  EXPECT_NEAR(out.u2, -0.084973647, 1e-8);
  EXPECT_NEAR(out.u, -5.378032096, 1e-8);  // (22)
  EXPECT_FALSE(out.fault);
}

TEST(AdaptiveIlcLaw, U1UsesThisSamplesWAndThetaNotThePreviousOnes) {
  AdaptiveIlcLaw law(AdaptiveVariant::Unconstrained, one_rule_params());
  Profile next{};
  const StepOutput out = second_step(law, next);
  // With w_prev, theta_prev instead: u1 = -0.5 + 0.185 - 0.2 = -0.515; with w_k, theta_k
  // (see UnconstrainedStepMatchesHandComputation): -0.78925.
  EXPECT_GT(std::abs(out.u1 - (-0.515)), 0.2);
  double dot = 0.0;
  const double xi[4] = {0.4, 1.25, 0.1, -0.1};
  for (int i = 0; i < 4; ++i) dot += next[static_cast<std::size_t>(i)] * xi[i];
  EXPECT_NEAR(out.u1, -5.0 * 0.1 - dot - next[4], 1e-12);
}

TEST(AdaptiveIlcLaw, UnconstrainedStepMatchesHandComputation) {
  AdaptiveIlcLaw law(AdaptiveVariant::Unconstrained, one_rule_params());
  Profile next{};
  const StepOutput out = second_step(law, next);
  EXPECT_NEAR(out.s_layer, 0.1, 1e-12);
  EXPECT_EQ(law.last_learning_factor(), 1.0);  // no barrier factor
  // (62): w = w_prev + gamma2 s_phi xi = w_prev + 0.1 [0.4, 1.25, 0.1, -0.1]
  EXPECT_NEAR(next[0], 0.14, 1e-12);
  EXPECT_NEAR(next[1], -0.075, 1e-12);
  EXPECT_NEAR(next[2], 0.31, 1e-12);
  EXPECT_NEAR(next[3], 0.04, 1e-12);
  // (63): theta = 0.2 + 0.1 = 0.3
  EXPECT_NEAR(next[4], 0.3, 1e-12);
  // (60): u1 = -gamma1 s_phi - w.xi - theta
  //   w.xi = 0.056 - 0.09375 + 0.031 - 0.004 = -0.01075
  //   u1 = -0.5 + 0.01075 - 0.3 = -0.78925
  EXPECT_NEAR(out.u1, -0.78925, 1e-12);
  // (64): rho = 0.01 + 0.01 * 0.1 * 0.25 * 0.78925 = 0.0101973125
  EXPECT_NEAR(next[5], 0.0101973125, 1e-12);
  // (65): varrho = 0.02 + 0.01 * 0.1 = 0.021
  EXPECT_NEAR(next[6], 0.021, 1e-12);
  // (61): u2 = -(0.0101973125 * 0.25 * 0.78925 + 0.021) * 1 = -0.0230120572
  EXPECT_NEAR(out.u2, -0.0230120572, 1e-10);
  EXPECT_NEAR(out.u, -0.8122620572, 1e-10);
}

TEST(AdaptiveIlcLaw, FixedLayerStepMatchesHandComputation) {
  AdaptiveIlcLaw law(AdaptiveVariant::FixedLayer, one_rule_params());
  law.begin_iteration();
  Profile next{};
  const StepOutput out = law.step(sample_at(kHalfLife), kPrev.data(), next.data());
  // eta = 0.15, s = 0.2: s_eta = 0.2 - 0.15 = 0.05, sat(s/eta) = 1, width reported = eta
  EXPECT_NEAR(out.width, 0.15, 1e-15);
  EXPECT_NEAR(out.s_layer, 0.05, 1e-12);
  // xi = [0.4, 1.25, 0.1, s_eta - s = -0.15]
  // (69): w = w_prev + 0.05 xi = [0.12, -0.1375, 0.305, 0.0425]
  EXPECT_NEAR(next[0], 0.12, 1e-12);
  EXPECT_NEAR(next[1], -0.1375, 1e-12);
  EXPECT_NEAR(next[2], 0.305, 1e-12);
  EXPECT_NEAR(next[3], 0.0425, 1e-12);
  // (70): theta = 0.2 + 0.05 = 0.25
  EXPECT_NEAR(next[4], 0.25, 1e-12);
  // (67): u1 = -gamma1 s_eta - w.xi - theta
  //   w.xi = 0.048 - 0.171875 + 0.0305 - 0.006375 = -0.09975
  //   u1 = -0.25 + 0.09975 - 0.25 = -0.40025
  EXPECT_NEAR(out.u1, -0.40025, 1e-12);
  // (71): rho = 0.01 + 0.01 * 0.05 * 0.25 * 0.40025 = 0.01005003125
  EXPECT_NEAR(next[5], 0.01005003125, 1e-12);
  // (72): varrho = 0.02 + 0.01 * 0.05 = 0.0205
  EXPECT_NEAR(next[6], 0.0205, 1e-12);
  // (68): u2 = -(0.01005003125 * 0.25 * 0.40025 + 0.0205) = -0.0215056313
  EXPECT_NEAR(out.u2, -0.0215056313, 1e-10);
  EXPECT_NEAR(out.u, -0.4217556313, 1e-10);
}

TEST(AdaptiveIlcLaw, FixedLayerIsNotZeroAtTimeZero) {
  // The time-invariant layer of Comparison B does not absorb the initial error.
  AdaptiveIlcLaw law(AdaptiveVariant::FixedLayer, one_rule_params());
  law.begin_iteration();
  Profile next{};
  const StepOutput out = law.step(sample_at(0.0), kPrev.data(), next.data());
  EXPECT_NEAR(out.s_layer, 0.05, 1e-12);  // 0.2 - 0.15
}

TEST(AdaptiveIlcLaw, FirstStepAtTimeZeroHasZeroLayerErrorAndKeepsSaturatedPrevious) {
  for (AdaptiveVariant v : {AdaptiveVariant::Barrier, AdaptiveVariant::Unconstrained}) {
    AdaptiveIlcLaw law(v, one_rule_params());
    law.begin_iteration();
    Profile next{};
    const StepOutput out = law.step(sample_at(0.0), kPrev.data(), next.data());
    EXPECT_EQ(out.s_layer, 0.0);
    EXPECT_NEAR(out.width, 0.2, 1e-12);  // phi(0) = |s(0)|
    for (std::size_t i = 0; i < kWidth; ++i) EXPECT_DOUBLE_EQ(next[i], kPrev[i]) << i;
    // u1 = -w.xi - theta with xi = [0.4, 1.25, 0.1, 0 - 0.2]:
    //   w.xi = 0.04 - 0.25 + 0.03 - 0.01 = -0.19, u1 = 0.19 - 0.2 = -0.01
    EXPECT_NEAR(out.u1, -0.01, 1e-12);
    // u2 = -(rho x1^2 |u1| + varrho) sat(s/phi) = -(0.01 * 0.25 * 0.01 + 0.02) * 1 = -0.020025
    EXPECT_NEAR(out.u2, -0.020025, 1e-12);
  }
}

TEST(AdaptiveIlcLaw, PreviousValuesOutsideTheBoundsAreSaturatedBeforeUse) {
  AdaptiveIlcLaw law(AdaptiveVariant::Barrier, one_rule_params());
  law.begin_iteration();
  const Profile wild = {7.0, -9.0, 3.0, 5.5, -12.0, -0.3, 0.7};
  Profile next{};
  const StepOutput out = law.step(sample_at(0.0), wild.data(), next.data());
  ASSERT_EQ(out.s_layer, 0.0);  // no learning increment at t = 0
  EXPECT_EQ(next[0], 5.0);      // sat_{-5,5}(7)
  EXPECT_EQ(next[1], -5.0);     // sat_{-5,5}(-9)
  EXPECT_EQ(next[2], 3.0);
  EXPECT_EQ(next[3], 5.0);   // sat_{-5,5}(5.5)
  EXPECT_EQ(next[4], -5.0);  // theta: sat_{-5,5}(-12)
  EXPECT_EQ(next[5], 0.0);   // rho: sat_{0,0.1}(-0.3)
  EXPECT_EQ(next[6], 0.1);   // varrho: sat_{0,0.1}(0.7)
  // u1 uses the saturated values: w.xi = 5*0.4 - 5*1.25 + 3*0.1 + 5*(-0.2) = -4.95,
  // u1 = 4.95 - (-5) = 9.95
  EXPECT_NEAR(out.u1, 9.95, 1e-12);
}

TEST(AdaptiveIlcLaw, BeginIterationRecordsANewS0) {
  AdaptiveIlcLaw law(AdaptiveVariant::Barrier, one_rule_params());
  Profile next{};
  law.begin_iteration();
  law.step(sample_at(0.0), kPrev.data(), next.data());  // |s0| = 0.2
  law.begin_iteration();
  StepInput in = sample_at(0.0);
  in.x1 = 0.75;  // e1 = 0.3, s = 0.7
  const StepOutput out = law.step(in, kPrev.data(), next.data());
  EXPECT_NEAR(out.width, 0.7, 1e-12);
  EXPECT_EQ(out.s_layer, 0.0);
}

// G = Ts g1_max F (gamma2 |xi|^2 + gamma3 |phi|^2 + gamma5) at the hand sample:
//   |xi|^2 = 0.16 + 1.5625 + 0.01 + 0.01 = 1.7425, |phi|^2 = 1, gamma5 = 0.01 -> 2.7525
constexpr double kExcitation = 1.7425 + 1.0 + 0.01;

TEST(AdaptiveIlcLawSafeguard, CapLimitsTheLoopGainToKappa) {
  AdaptiveLawParams p = one_rule_params();
  p.safeguard = SafeguardMode::Cap;
  p.period = 0.01;  // f_max = 1 / (0.01 * 4 * 2.7525) = 9.082652 < F = 18.807870
  AdaptiveIlcLaw law(AdaptiveVariant::Barrier, p);
  Profile next{};
  const StepOutput out = second_step(law, next);
  const double F = law.last_learning_factor();
  EXPECT_NEAR(F, 9.082652134, 1e-8);
  EXPECT_NEAR(p.period * p.g1_max * F * kExcitation, p.kappa, 1e-12);  // active: equality
  // w = w_prev + 0.1 F xi with the capped F: w0 = 0.1 + 0.9082652 * 0.4 = 0.463306085
  EXPECT_NEAR(next[0], 0.463306085, 1e-8);
  // u1 = -0.135 - 0.27425 F = -2.625917348
  EXPECT_NEAR(out.u1, -2.625917348, 1e-8);
}

TEST(AdaptiveIlcLawSafeguard, CapLeavesASmallFactorUnchanged) {
  AdaptiveLawParams p = one_rule_params();
  p.safeguard = SafeguardMode::Cap;
  p.period = 2e-4;  // f_max = 1 / (2e-4 * 4 * 2.7525) = 454.13 > F
  AdaptiveIlcLaw law(AdaptiveVariant::Barrier, p);
  Profile next{};
  second_step(law, next);
  EXPECT_NEAR(law.last_learning_factor(), 0.26 / (0.24 * 0.24 * 0.24), 1e-9);
  EXPECT_LE(p.period * p.g1_max * law.last_learning_factor() * kExcitation, p.kappa);
}

TEST(AdaptiveIlcLawSafeguard, NormalizeDividesTheFactorByOnePlusGOverKappa) {
  AdaptiveLawParams p = one_rule_params();
  p.safeguard = SafeguardMode::Normalize;
  p.period = 0.01;
  AdaptiveIlcLaw law(AdaptiveVariant::Barrier, p);
  Profile next{};
  second_step(law, next);
  const double F = 0.26 / (0.24 * 0.24 * 0.24);            // 18.807870
  const double G = p.period * p.g1_max * F * kExcitation;  // 0.04 * 2.7525 * F = 2.070746
  // F / (1 + G / kappa) = 18.807870 / 3.070746 = 6.124852768
  EXPECT_NEAR(law.last_learning_factor(), F / (1.0 + G / p.kappa), 1e-9);
  EXPECT_NEAR(law.last_learning_factor(), 6.124852768, 1e-8);
}

TEST(AdaptiveIlcLawSafeguard, PastTheBarrierTheFactorStaysPositiveAndBounded) {
  AdaptiveLawParams p = one_rule_params();
  p.b_s = 0.05;  // s_phi = 0.1 > b_s: varpi2 < 0
  p.safeguard = SafeguardMode::Cap;
  p.period = 0.01;
  AdaptiveIlcLaw law(AdaptiveVariant::Barrier, p);
  Profile next{};
  const StepOutput out = second_step(law, next);
  // The factor is the cap f_max = 9.082652; feedback gamma1 max(varpi2, 0) = 0.
  EXPECT_NEAR(law.last_learning_factor(), 9.082652134, 1e-8);
  EXPECT_TRUE(std::isfinite(out.u));
}

TEST(AdaptiveIlcLaw, NanInputCommandsZeroAndCarriesTheProfileOver) {
  for (AdaptiveVariant v : {AdaptiveVariant::Barrier, AdaptiveVariant::Unconstrained, AdaptiveVariant::FixedLayer}) {
    AdaptiveIlcLaw law(v, one_rule_params());
    law.begin_iteration();
    StepInput in = sample_at(0.1);
    in.x2 = std::numeric_limits<double>::quiet_NaN();
    Profile next{};
    next.fill(-99.0);
    const StepOutput out = law.step(in, kPrev.data(), next.data());
    EXPECT_TRUE(out.fault);
    EXPECT_EQ(out.u, 0.0);
    for (std::size_t i = 0; i < kWidth; ++i) EXPECT_EQ(next[i], kPrev[i]) << i;
  }
}

TEST(AdaptiveIlcLaw, InfiniteReferenceIsAFaultToo) {
  AdaptiveIlcLaw law(AdaptiveVariant::Barrier, one_rule_params());
  law.begin_iteration();
  StepInput in = sample_at(0.1);
  in.ref.x1dd = std::numeric_limits<double>::infinity();
  Profile next{};
  const StepOutput out = law.step(in, kPrev.data(), next.data());
  EXPECT_TRUE(out.fault);
  EXPECT_EQ(out.u, 0.0);
  EXPECT_EQ(next, kPrev);
}

TEST(LawFactory, BuildsEveryLawByName) {
  for (const char* name : {"blf", "unconstrained", "fixed-layer", "pd-ilc"}) {
    const auto kind = law_kind_from_name(name);
    ASSERT_TRUE(kind.has_value()) << name;
    EXPECT_STREQ(law_name(*kind), name);
    LawParams lp;
    lp.kind = *kind;
    const auto law = make_law(lp);
    ASSERT_NE(law, nullptr);
    EXPECT_STREQ(law->name(), name);
  }
  EXPECT_FALSE(law_kind_from_name("foo").has_value());
}

}  // namespace
}  // namespace pam::math

// The robust variant (law.robust.*), by hand. Same one-rule profile [w0..w3, theta, rho, varrho].
namespace pam::math {
namespace {

// A second step at t = ln2/5 with s_phi = 0.1 (see second_step), for the Unconstrained variant
// (factor 1), with the given robust settings.
StepOutput robust_second_step(const RobustParams& r, Profile& next) {
  AdaptiveLawParams p = one_rule_params();
  p.robust = r;
  AdaptiveIlcLaw law(AdaptiveVariant::Unconstrained, p);
  return second_step(law, next);
}

TEST(AdaptiveIlcLawRobust, AllOffIsBitIdenticalToThePrintedLaw) {
  // (second_step expects s_phi(0) = 0, which fixed-layer does not have; it shares the code path.)
  for (auto v : {AdaptiveVariant::Barrier, AdaptiveVariant::Unconstrained}) {
    AdaptiveIlcLaw printed(v, one_rule_params());
    AdaptiveLawParams p = one_rule_params();
    p.robust = RobustParams{};
    AdaptiveIlcLaw robust_off(v, p);
    Profile a{}, b{};
    const StepOutput oa = second_step(printed, a);
    const StepOutput ob = second_step(robust_off, b);
    EXPECT_EQ(oa.u, ob.u);
    EXPECT_EQ(a, b);
    // end_iteration does nothing when every robust key is off.
    Profile c = a;
    robust_off.end_iteration(c.data(), 1);
    EXPECT_EQ(c, a);
  }
}

TEST(AdaptiveIlcLawRobust, DeadZoneLearnsFromTheErrorBeyondIt) {
  // s_phi = 0.1, dead zone 0.04: the learning laws see 0.1 - 0.04 = 0.06 instead of 0.1.
  Profile next{};
  const StepOutput out = robust_second_step({0.0, 0.0, 0.04, 0.0, false}, next);
  EXPECT_NEAR(out.s_layer, 0.1, 1e-12);  // reported and fed back unchanged
  // (62): w = w_prev + 0.06 [0.4, 1.25, 0.1, -0.1] = [0.124, -0.125, 0.306, 0.044]
  EXPECT_NEAR(next[0], 0.124, 1e-12);
  EXPECT_NEAR(next[1], -0.125, 1e-12);
  EXPECT_NEAR(next[2], 0.306, 1e-12);
  EXPECT_NEAR(next[3], 0.044, 1e-12);
  EXPECT_NEAR(next[4], 0.26, 1e-12);  // (63): theta = 0.2 + 0.06
  // (60): u1 = -gamma1 s_phi - w.xi - theta, the feedback on s_phi = 0.1:
  //   w.xi = 0.0496 - 0.15625 + 0.0306 - 0.0044 = -0.08045; u1 = -0.5 + 0.08045 - 0.26 = -0.67955
  EXPECT_NEAR(out.u1, -0.67955, 1e-12);
  EXPECT_NEAR(next[6], 0.0206, 1e-12);  // (65): varrho = 0.02 + 0.01 * 0.06
}

TEST(AdaptiveIlcLawRobust, InsideTheDeadZoneNothingIsLearned) {
  // s_phi = 0.1 < dead zone 0.2: next = sat(prev), u1 = -gamma1 s_phi - w_prev.xi - theta_prev.
  Profile next{};
  const StepOutput out = robust_second_step({0.0, 0.0, 0.2, 0.0, false}, next);
  for (int i = 0; i < kWidth; ++i) EXPECT_EQ(next[i], kPrev[i]) << i;
  // w_prev.xi = 0.04 - 0.25 + 0.03 - 0.005 = -0.185; u1 = -0.5 + 0.185 - 0.2 = -0.515
  EXPECT_NEAR(out.u1, -0.515, 1e-12);
}

TEST(AdaptiveIlcLawRobust, BeforeLearnAfterNothingIsLearnedButTheFeedbackActs) {
  Profile next{};
  const StepOutput early = robust_second_step({0.0, 0.0, 0.0, 1.0, false}, next);  // t = 0.139 < 1
  for (int i = 0; i < kWidth; ++i) EXPECT_EQ(next[i], kPrev[i]) << i;
  EXPECT_NEAR(early.u1, -0.515, 1e-12);
  Profile later{};
  robust_second_step({0.0, 0.0, 0.0, 0.1, false}, later);  // t = 0.139 >= 0.1: learns as printed
  EXPECT_NEAR(later[0], 0.14, 1e-12);
}

TEST(AdaptiveIlcLawRobust, ProjectionKeepsTheUpdatedParametersInsideTheBounds) {
  AdaptiveLawParams p = one_rule_params();
  p.w_max = 0.32;         // w2 = 0.3 + 0.1 * 0.1 = 0.31 stays, w0 = 0.14 stays
  p.theta_max = 0.25;     // theta = 0.3 is projected to 0.25
  p.varrho_max = 0.0205;  // varrho = 0.02 + 0.001 = 0.021 is projected to 0.0205
  Profile printed{}, projected{};
  {
    AdaptiveIlcLaw law(AdaptiveVariant::Unconstrained, p);
    second_step(law, printed);
  }
  p.robust.projection = true;
  AdaptiveIlcLaw law(AdaptiveVariant::Unconstrained, p);
  const StepOutput out = second_step(law, projected);
  EXPECT_NEAR(printed[4], 0.3, 1e-12);  // as printed: sat(theta_prev) + increment, past the bound
  EXPECT_NEAR(printed[6], 0.021, 1e-12);
  EXPECT_EQ(projected[4], 0.25);
  EXPECT_EQ(projected[6], 0.0205);
  EXPECT_NEAR(projected[0], 0.14, 1e-12);
  EXPECT_NEAR(projected[2], 0.31, 1e-12);
  // u1 uses the projected theta: -0.5 + 0.01075 - 0.25
  EXPECT_NEAR(out.u1, -0.73925, 1e-12);
}

// A profile of 5 samples, width 7: column 0 an impulse, column 1 constant, the others 0.
std::array<double, 5 * kWidth> impulse_profile() {
  std::array<double, 5 * kWidth> a{};
  a[2 * kWidth + 0] = 4.0;
  for (int i = 0; i < 5; ++i) a[static_cast<std::size_t>(i * kWidth + 1)] = 3.0;
  return a;
}

TEST(AdaptiveIlcLawRobust, QFilterIsAZeroPhaseLowPassOfEveryColumn) {
  // a = exp(-2 pi fc Ts) = 0.5 for fc = ln 2 / (2 pi Ts). Column 0 = [0, 0, 4, 0, 0]:
  //   forward  y = 0.5 y + 0.5 x from y = x0:  [0, 0, 2, 1, 0.5]
  //   backward from y = 0.5:                   [0.34375, 0.6875, 1.375, 0.75, 0.5]
  AdaptiveLawParams p = one_rule_params();
  p.robust.q_cutoff_hz = std::log(2.0) / (2.0 * M_PI * p.period);
  AdaptiveIlcLaw law(AdaptiveVariant::Barrier, p);
  auto a = impulse_profile();
  law.end_iteration(a.data(), 5);
  const double expected[5] = {0.34375, 0.6875, 1.375, 0.75, 0.5};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(a[static_cast<std::size_t>(i * kWidth)], expected[i], 1e-12) << i;
    EXPECT_NEAR(a[static_cast<std::size_t>(i * kWidth + 1)], 3.0, 1e-12) << i;  // a constant passes unchanged
    for (int c = 2; c < kWidth; ++c) EXPECT_EQ(a[static_cast<std::size_t>(i * kWidth + c)], 0.0);
  }
}

TEST(AdaptiveIlcLawRobust, LeakageScalesTheProfileTowardsZeroBeforeQ) {
  AdaptiveLawParams p = one_rule_params();
  p.robust.leakage = 0.25;
  {
    AdaptiveIlcLaw law(AdaptiveVariant::Barrier, p);
    auto a = impulse_profile();
    law.end_iteration(a.data(), 5);
    EXPECT_EQ(a[2 * kWidth], 3.0);  // 4 * 0.75
    EXPECT_EQ(a[1], 2.25);          // 3 * 0.75
    EXPECT_EQ(a[0], 0.0);
  }
  p.robust.q_cutoff_hz = std::log(2.0) / (2.0 * M_PI * p.period);
  AdaptiveIlcLaw law(AdaptiveVariant::Barrier, p);
  auto a = impulse_profile();
  law.end_iteration(a.data(), 5);
  EXPECT_NEAR(a[2 * kWidth], 0.75 * 1.375, 1e-12);  // linear: leakage then Q = 0.75 Q
  EXPECT_NEAR(a[4 * kWidth + 1], 2.25, 1e-12);
}

}  // namespace
}  // namespace pam::math

// The named profile layout (profile_layout.hpp).
namespace pam::math {
namespace {

TEST(ProfileLayout, AdaptiveLawsNameWThetaRhoVarrhoInTheirOrder) {
  AdaptiveIlcLaw law(AdaptiveVariant::Barrier, AdaptiveLawParams{});  // 7 x 7 rules
  const ProfileLayout l = law.layout();
  ASSERT_EQ(l.width(), law.profile_width());
  EXPECT_EQ(l.width(), 55);
  EXPECT_EQ(l.columns[0], "w0");
  EXPECT_EQ(l.columns[3], "w3");
  EXPECT_EQ(l.columns[4], "theta0");
  EXPECT_EQ(l.columns[52], "theta48");
  EXPECT_EQ(l.index("rho"), 53);
  EXPECT_EQ(l.index("varrho"), 54);
  EXPECT_EQ(l.index("u_ff"), -1);
  // The one-rule case of the hand computations above: [w0..w3, theta0, rho, varrho].
  AdaptiveIlcLaw one(AdaptiveVariant::Unconstrained, one_rule_params());
  EXPECT_EQ(one.layout().columns, (std::vector<std::string>{"w0", "w1", "w2", "w3", "theta0", "rho", "varrho"}));
}

TEST(ProfileLayout, FromTheStoredLawNameAndWidth) {
  EXPECT_EQ(layout_for("blf", 55)->columns, adaptive_layout(49).columns);
  EXPECT_EQ(layout_for("fixed-layer", 7)->index("theta0"), 4);
  EXPECT_EQ(layout_for("pd-ilc", 1)->columns, std::vector<std::string>{"u_ff"});
  EXPECT_FALSE(layout_for("pd-ilc", 2).has_value());
  EXPECT_FALSE(layout_for("blf", 6).has_value());  // no room for a rule
  EXPECT_FALSE(layout_for("nonsense", 55).has_value());
  LawParams pd_params;  // by member, not positionally: a law with parameters of its own adds a member
  pd_params.kind = LawKind::PdIlc;
  const auto pd = make_law(pd_params);
  EXPECT_EQ(pd->layout().width(), pd->profile_width());
}

}  // namespace
}  // namespace pam::math

// The law registry (law_table() in law_factory.hpp): each row makes the law it names, with the layout
// it gives; the look-ups follow the table; an unknown name says which names there are.
namespace pam::math {
namespace {

TEST(LawRegistry, EveryRowMakesALawWhoseNameAndLayoutMatchTheRow) {
  ASSERT_GT(law_table().size(), 0u);
  for (const LawEntry& row : law_table()) {
    LawParams params;
    params.kind = row.kind;
    for (const auto& law : {row.make(params), make_law(params)}) {
      ASSERT_NE(law, nullptr) << row.name;
      EXPECT_STREQ(law->name(), row.name);
      const ProfileLayout made = law->layout();
      EXPECT_EQ(made.width(), law->profile_width()) << row.name;
      const auto from_row = row.layout(law->profile_width());
      ASSERT_TRUE(from_row.has_value()) << row.name;
      EXPECT_EQ(from_row->columns, made.columns) << row.name;
      // The store's export finds the same layout from the name and width alone.
      ASSERT_TRUE(layout_for(row.name, law->profile_width()).has_value()) << row.name;
      EXPECT_EQ(layout_for(row.name, law->profile_width())->columns, made.columns) << row.name;
    }
    EXPECT_FALSE(row.layout(0).has_value()) << row.name;  // no law stores an empty profile
  }
  // The adaptive rows follow the rule count: one rule (7 columns) as well as 49 (55).
  AdaptiveLawParams one = one_rule_params();
  for (const char* name : {"blf", "unconstrained", "fixed-layer"}) {
    LawParams params;
    params.kind = law_entry(name).kind;
    params.adaptive = one;
    const auto law = make_law(params);
    EXPECT_EQ(law->profile_width(), 7) << name;
    EXPECT_EQ(law_entry(name).layout(7)->columns, law->layout().columns) << name;
  }
}

TEST(LawRegistry, KindsAndNamesAreEachOnceAndTheListsFollowTheTable) {
  std::set<LawKind> kinds;
  std::set<std::string> names;
  std::vector<std::string> in_order, paper;
  for (const LawEntry& row : law_table()) {
    EXPECT_TRUE(kinds.insert(row.kind).second) << row.name;
    EXPECT_TRUE(names.insert(row.name).second) << row.name;
    EXPECT_FALSE(std::string(row.summary).empty()) << row.name;
    in_order.emplace_back(row.name);
    if (row.paper) paper.emplace_back(row.name);
    EXPECT_EQ(&law_entry(row.kind), &row);
    EXPECT_EQ(&law_entry(row.name), &row);
    EXPECT_EQ(find_law(row.name), &row);
    EXPECT_STREQ(law_name(row.kind), row.name);
    EXPECT_EQ(law_kind_from_name(row.name), row.kind);
  }
  EXPECT_EQ(law_names(), in_order);
  EXPECT_EQ(paper_law_names(), paper);
  // The laws there were before the registry keep their order (pam-sim --law all runs them so); the
  // paper's are these three.
  const std::vector<std::string> before = {"blf", "unconstrained", "fixed-layer", "pd-ilc"};
  ASSERT_GE(law_names().size(), before.size());
  EXPECT_TRUE(std::equal(before.begin(), before.end(), law_names().begin()));
  EXPECT_EQ(paper_law_names(), (std::vector<std::string>{"blf", "unconstrained", "fixed-layer"}));
}

TEST(LawRegistry, AnUnknownNameIsAnErrorListingTheKnownOnes) {
  EXPECT_EQ(find_law("foo"), nullptr);
  EXPECT_FALSE(layout_for("foo", 7).has_value());
  try {
    (void)law_entry("foo");
    FAIL() << "law_entry(\"foo\") did not throw";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown law 'foo'"), std::string::npos) << m;
    for (const auto& name : law_names()) EXPECT_NE(m.find(name), std::string::npos) << name << " not in: " << m;
  }
  // A kind outside the table (a cast, never a configured law): no name, no law.
  const auto bogus = static_cast<LawKind>(99);
  EXPECT_STREQ(law_name(bogus), "?");
  LawParams params;
  params.kind = bogus;
  EXPECT_THROW(make_law(params), std::invalid_argument);
  EXPECT_THROW(law_entry(bogus), std::invalid_argument);
}

}  // namespace
}  // namespace pam::math

// Every law of the registry has the one guard (control_law.hpp): each of the six inputs not finite in
// turn -> fault, nothing commanded, the profile of iteration k-1 carried over unchanged at the sample.
namespace pam::math {
namespace {

TEST(LawRegistry, EveryLawCarriesItsProfileOverANonFiniteInput) {
  for (const LawEntry& entry : law_table()) {
    SCOPED_TRACE(entry.name);
    LawParams params;
    params.kind = entry.kind;
    auto law = make_law(params);
    const int n = law->profile_width();
    std::vector<double> prev(n), next(n, -7.0);
    for (int i = 0; i < n; ++i) prev[i] = 0.01 * (i + 1);
    for (int which = 0; which < 6; ++which) {
      for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
        StepInput in;
        in.t = 0.1;
        in.x1 = 0.2;
        in.ref.x1d = 0.5;
        double* fields[6] = {&in.t, &in.x1, &in.x2, &in.ref.x1d, &in.ref.x2d, &in.ref.x1dd};
        *fields[which] = bad;
        law->begin_iteration();
        const StepOutput out = law->step(in, prev.data(), next.data());
        EXPECT_TRUE(out.fault) << "input " << which;
        EXPECT_EQ(out.u, 0.0) << "input " << which;
        EXPECT_EQ(next, prev) << "input " << which;
        std::fill(next.begin(), next.end(), -7.0);
      }
    }
  }
}

}  // namespace
}  // namespace pam::math
