// The PAM joint model (1)-(6), Table 1, the Section V disturbance, valve limits and RK4.
#include "math/pam_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace pam::math {
namespace {

DisturbanceParams no_disturbance() {
  DisturbanceParams d;
  d.c0 = d.c1 = d.c2 = d.c3 = d.c4 = 0.0;
  return d;
}

DisturbanceParams section5_disturbance() {
  DisturbanceParams d;
  d.c0 = 2.0;
  d.c1 = 0.5;
  d.c2 = 0.8;
  d.c3 = 0.2;
  d.c4 = 0.2;
  return d;
}

TEST(DeriveConstants, Table1GivesTheErrataValues) {
  const DerivedConstants c = derive_constants(PamParams{});
  // h1 = 2/J alpha0 r^2 (2 alpha1 eps0 + alpha2) / l0 = 0.2 * 0.9 * 16 * 2.5 / 20 = 0.36
  EXPECT_NEAR(c.h1, 0.36, 1e-12);
  // h2 = -b_v / J = -2 / 10
  EXPECT_NEAR(c.h2, -0.2, 1e-12);
  // g1 = 2/J alpha0 alpha_u r (alpha1 eps0^2 + alpha2 eps0 + alpha3) = 0.72 * 5 = 3.6
  EXPECT_NEAR(c.g1, 3.6, 1e-12);
  // g2 = 2/J alpha0 alpha_u r alpha1 (r / l0)^2 = 0.72 * 0.04 = 0.0288
  EXPECT_NEAR(c.g2, 0.0288, 1e-12);
}

TEST(PamDerivative, WithUnclippedSymmetricVoltagesEqualsModel6) {
  const PamParams p;
  const DisturbanceParams d = section5_disturbance();
  const PlantState x{0.3, -0.4};
  const double u = 0.8, noise = 0.25;
  const ValveVoltages v = valve_map(u, p, ValveLimits{});
  ASSERT_FALSE(v.clipped);
  const PlantState dx = pam_derivative(p, d, x, v.u_l, v.u_r, noise);
  EXPECT_DOUBLE_EQ(dx.x1, -0.4);
  // d_v = 2 + 0.5 * 0.09 * 0.16 + 0.8 sin(0.3) (-0.4) + 0.2 sgn(-0.12) + 0.2 * 0.25
  //     = 2 + 0.0072 - 0.32 * 0.2955202067 - 0.2 + 0.05 = 1.7626335339
  const double d_v = 1.7626335339;
  // (6): x2' = u_o h1 x1 + h2 x2 + (g1 + g2 x1^2) u + d_v / J
  //          = 2.5 * 0.36 * 0.3 + 0.08 + (3.6 + 0.0288 * 0.09) * 0.8 + 0.17626335339
  //          = 0.27 + 0.08 + 2.8820736 + 0.17626335339 = 3.40833695339
  EXPECT_NEAR(dx.x2, 0.27 + 0.08 + 3.602592 * 0.8 + d_v / 10.0, 1e-9);
  EXPECT_NEAR(dx.x2, 3.4083369534, 1e-9);
}

TEST(PamDerivative, EqualVoltagesAtZeroAngleGiveNoMuscleTorque) {
  // At x1 = 0 both muscles have the same force coefficient: x2' = (-b_v x2 + d_v) / J.
  const PamParams p;
  const PlantState x{0.0, 0.5};
  // d_v = c0 + 0 + 0.8 sin(0) 0.5 + 0.2 sgn(0) + 0.2 * 1 = 2 + 0.2 = 2.2
  const PlantState dx = pam_derivative(p, section5_disturbance(), x, 4.0, 4.0, 1.0);
  EXPECT_NEAR(dx.x2, (-2.0 * 0.5 + 2.2) / 10.0, 1e-12);  // 0.12
}

TEST(ValveMap, MapsUToPreloadPlusMinusAlphaU) {
  const ValveVoltages v = valve_map(1.0, PamParams{}, ValveLimits{});
  EXPECT_DOUBLE_EQ(v.u_l, 3.5);  // 2.5 + 1
  EXPECT_DOUBLE_EQ(v.u_r, 1.5);  // 2.5 - 1
  EXPECT_FALSE(v.clipped);
}

TEST(ValveMap, ClampsToTheValveRangeAndFlagsIt) {
  // u = 4: u_l = 6.5 (inside), u_r = -1.5 -> 0
  ValveVoltages v = valve_map(4.0, PamParams{}, ValveLimits{});
  EXPECT_DOUBLE_EQ(v.u_l, 6.5);
  EXPECT_DOUBLE_EQ(v.u_r, 0.0);
  EXPECT_TRUE(v.clipped);
  // u = -9: u_l = -6.5 -> 0, u_r = 11.5 -> 10
  v = valve_map(-9.0, PamParams{}, ValveLimits{});
  EXPECT_DOUBLE_EQ(v.u_l, 0.0);
  EXPECT_DOUBLE_EQ(v.u_r, 10.0);
  EXPECT_TRUE(v.clipped);
}

TEST(ClampValves, ClampsEachSideAndReplacesANonFiniteOneBySafe) {
  const ValveLimits lim{1.0, 9.0};
  ValveVoltages v = clamp_valves(3.0, 8.0, lim, 2.5);  // both inside
  EXPECT_EQ(v.u_l, 3.0);
  EXPECT_EQ(v.u_r, 8.0);
  EXPECT_FALSE(v.clipped);
  v = clamp_valves(0.5, 9.5, lim, 2.5);  // both outside
  EXPECT_EQ(v.u_l, 1.0);
  EXPECT_EQ(v.u_r, 9.0);
  EXPECT_TRUE(v.clipped);
  v = clamp_valves(std::numeric_limits<double>::quiet_NaN(), 4.0, lim, 2.5);
  EXPECT_EQ(v.u_l, 2.5);
  EXPECT_EQ(v.u_r, 4.0);
  EXPECT_TRUE(v.clipped);
  v = clamp_valves(4.0, -std::numeric_limits<double>::infinity(), lim, 0.0);  // a safe value outside: clamped
  EXPECT_EQ(v.u_r, 1.0);
  EXPECT_TRUE(v.clipped);
}

TEST(ValveMap, OnTheLimitIsNotClipped) {
  // u = 2.5: u_l = 5, u_r = 0 exactly on the lower limit
  const ValveVoltages v = valve_map(2.5, PamParams{}, ValveLimits{});
  EXPECT_DOUBLE_EQ(v.u_r, 0.0);
  EXPECT_FALSE(v.clipped);
}

TEST(ValveMap, NonFiniteUGivesPreloadAndClipped) {
  for (double u : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    const ValveVoltages v = valve_map(u, PamParams{}, ValveLimits{});
    EXPECT_DOUBLE_EQ(v.u_l, 2.5);
    EXPECT_DOUBLE_EQ(v.u_r, 2.5);
    EXPECT_TRUE(v.clipped);
  }
}

TEST(PamPlant, ResetIsReproducibleFromSeedAndIteration) {
  PamPlant a{PlantParams{}}, b{PlantParams{}};
  a.reset(42, 3);
  b.reset(7, 1);
  b.reset(42, 3);
  EXPECT_EQ(a.state().x1, b.state().x1);
  EXPECT_EQ(a.state().x2, b.state().x2);
}

TEST(PamPlant, InitialStatesDifferAcrossIterationsAndStayInSection5Box) {
  PamPlant plant{PlantParams{}};
  double first_x1 = 0.0;
  int distinct = 0;
  for (std::uint64_t k = 1; k <= 20; ++k) {
    plant.reset(1, k);
    const PlantState x = plant.state();
    // [0.7 + 0.1 rand2, -0.05 + 0.05 rand3], rand in [0, 1)
    EXPECT_GE(x.x1, 0.7);
    EXPECT_LE(x.x1, 0.8);
    EXPECT_GE(x.x2, -0.05);
    EXPECT_LE(x.x2, 0.0);
    if (k == 1)
      first_x1 = x.x1;
    else if (x.x1 != first_x1)
      ++distinct;
  }
  EXPECT_EQ(distinct, 19);
}

TEST(PamPlant, DifferentSeedsGiveDifferentInitialStates) {
  PamPlant plant{PlantParams{}};
  plant.reset(1, 1);
  const PlantState a = plant.state();
  plant.reset(2, 1);
  EXPECT_NE(a.x1, plant.state().x1);
  EXPECT_NE(a.x2, plant.state().x2);
}

PlantParams free_decay(double x1_0, double x2_0, int substeps) {
  PlantParams p;
  p.disturbance = no_disturbance();
  p.initial_state.x1 = x1_0;
  p.initial_state.x1_spread = 0.0;
  p.initial_state.x2 = x2_0;
  p.initial_state.x2_spread = 0.0;
  p.substeps = substeps;
  return p;
}

TEST(PamPlant, OneRk4StepMatchesTheHandComputedStep) {
  // Both valves at 0 V and no disturbance: x1' = x2, x2' = c x2 with c = -b_v/J = -0.2.
  // One RK4 step of h = 0.1 with z = c h = -0.02:
  //   x2+ = x2 (1 + z + z^2/2 + z^3/6 + z^4/24) = x2 * 0.98019867333
  //   x1+ = x1 + h x2 (1 + z/2 + z^2/6 + z^3/24) = x1 + h x2 * 0.99006633333
  PamPlant plant(free_decay(0.4, 1.0, 1));
  plant.reset(1, 1);
  plant.step(0.0, 0.0, 0.1, 0);
  EXPECT_NEAR(plant.state().x2, 0.98019867333, 1e-11);
  EXPECT_NEAR(plant.state().x1, 0.4 + 0.1 * 0.99006633333, 1e-11);
}

TEST(PamPlant, SubstepsConvergeToTheAnalyticSolution) {
  // x2(t) = x2_0 e^{-0.2 t}, x1(t) = x1_0 + x2_0 (1 - e^{-0.2 t}) / 0.2; at t = 1:
  //   e^{-0.2} = 0.8187307531, x2 = 0.8187307531, x1 = 0.4 + 0.9063462346 = 1.3063462346
  // 10 RK4 steps of h = 0.1: local error of x2 ~ |z|^5 / 120 = 0.02^5 / 120 = 2.7e-11 per step,
  // so the global error is a few 1e-10; a wrong integrator (Euler: e^{-0.2} vs 0.98^10 = 0.817)
  // would miss by 1e-3.
  PamPlant plant(free_decay(0.4, 1.0, 10));
  plant.reset(1, 1);
  plant.step(0.0, 0.0, 1.0, 0);
  EXPECT_NEAR(plant.state().x2, 0.8187307531, 5e-9);
  EXPECT_NEAR(plant.state().x1, 1.3063462346, 5e-9);
}

TEST(PamPlant, ConstantDisturbanceAcceleratesAtC0OverJ) {
  // Only c0 = 2, x2(0) = 0, both valves at 0 V (no muscle torque).
  PlantParams p = free_decay(0.0, 0.0, 1);
  p.disturbance.c0 = 2.0;
  PamPlant plant(p);
  plant.reset(1, 1);
  plant.step(0.0, 0.0, 1e-3, 0);
  // x2' = (2 - 2 x2) / 10 -> x2(h) = 1 - e^{-0.2 h} = 1.99980e-4 at h = 1e-3
  EXPECT_NEAR(plant.state().x2, 1.0 - std::exp(-0.2e-3), 1e-14);
}

TEST(PamPlant, StateOkWithinLimits) {
  PamPlant plant{PlantParams{}};
  plant.reset(1, 1);
  EXPECT_TRUE(plant.state_ok());
}

TEST(PamPlant, StateNotOkBeyondTheAngleLimit) {
  PlantParams p;
  p.x1_limit = 0.5;  // the initial x1 is at least 0.7
  PamPlant plant(p);
  plant.reset(1, 1);
  EXPECT_FALSE(plant.state_ok());
}

TEST(PamPlant, StateNotOkBeyondTheVelocityLimit) {
  PlantParams p = free_decay(0.0, 150.0, 1);  // x2_limit = 100
  PamPlant plant(p);
  plant.reset(1, 1);
  EXPECT_FALSE(plant.state_ok());
}

TEST(PamPlant, StateNotOkWhenNotFinite) {
  PlantParams p = free_decay(std::numeric_limits<double>::quiet_NaN(), 0.0, 1);
  PamPlant plant(p);
  plant.reset(1, 1);
  EXPECT_FALSE(plant.state_ok());
}

}  // namespace
}  // namespace pam::math
