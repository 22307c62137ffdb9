// The gateway against the emulated rig in-process, on a simulated clock: start-up checks, homing
// to the start region within its bounds, the valve setpoints clamped before they leave, each
// sensor fault -> the safe output and a latched fault, cleared only by clear_fault().
#include "rig/gateway.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "config/experiment.hpp"
#include "rig/emulator.hpp"
#include "rig/homing.hpp"
#include "support/emulator_driver.hpp"

namespace pam::rig {
namespace {

struct Rig {
  config::Experiment e;
  double clock = 0.0;
  std::unique_ptr<EmulatorCore> core;
  std::unique_ptr<Gateway> gw;
  explicit Rig(config::Experiment ex, EmulatorOptions o = {}) : e(std::move(ex)) {
    core = std::make_unique<EmulatorCore>(emulator_setup(e), o);
    gw = std::make_unique<Gateway>(gateway_setup(e), std::make_unique<test::EmulatorDriver>(*core, e.gateway, clock));
  }
  void tick() { clock += e.trial.period; }
  // Homes, returning the time it took (or a negative number on failure).
  double home() {
    const double t0 = clock;
    gw->start_homing(clock);
    for (int i = 0; i < 10000; ++i) {
      tick();
      const auto s = gw->home(clock);
      if (s == HomingState::Ready) return clock - t0;
      if (s == HomingState::Failed) return -1.0;
    }
    return -1.0;
  }
};

config::Experiment gateway_experiment() {
  config::Experiment e;
  e.plant_service.backend = "gateway";
  e.plant_service.clock = "realtime";
  e.trial.period = 0.005;
  return e;
}

class HomingFrom : public ::testing::TestWithParam<double> {};

TEST_P(HomingFrom, BoundedPidBringsTheSimulatedJointToTheStartRegion) {
  // Against the model itself (no sensor): from rest at the start angle to x1_0 = 0.7 rad; -2.5 and
  // 2.5 are the emulator's end stops, where the joint lies after a long time at the safe output.
  const auto e = gateway_experiment();
  math::PlantParams p = e.plant;
  p.initial_state = {GetParam(), 0.0, 0.0, 0.0};
  p.substeps = 5;
  math::PamPlant plant(p);
  plant.reset(1, 0);
  Homing h(e.gateway, 0.7, p.pam);
  h.start(0.0);
  double t = 0.0, max_u = 0.0, overshoot = 0.0;
  const double side = GetParam() < 0.7 ? 1.0 : -1.0;  // the way to the start angle
  while (h.state() != HomingState::Ready && t < 20.0) {
    const double u = h.step(t, plant.state().x1, plant.state().x2, 0.005);
    max_u = std::max(max_u, std::abs(u));
    const auto v = math::valve_map(u, p.pam, p.valves);
    plant.step(v.u_l, v.u_r, 0.005, static_cast<std::uint64_t>(t / 0.005));
    t += 0.005;
    overshoot = std::max(overshoot, side * (plant.state().x1 - 0.7));
  }
  EXPECT_EQ(h.state(), HomingState::Ready) << "x1 " << plant.state().x1;
  EXPECT_LE(max_u, e.gateway.homing_u_max + 1e-12);
  EXPECT_NEAR(plant.state().x1, 0.7, e.gateway.homing_tolerance);
  EXPECT_LT(t, e.gateway.homing_timeout);
  // The reference at gateway.homing.speed (1 rad/s), arriving at rest, with the model's input fed forward:
  // 0.003-0.008 rad past the start angle (the PID alone behind a reference that stops dead: 0.13-0.18 rad;
  // a step to it: 1.97 rad from -2.5, into the other end stop; 0.36-0.42 from 0 and 2.5).
  EXPECT_LT(overshoot, 0.02);
  std::printf("homing %g -> 0.7 rad: ready after %.2f s, max |u| %.2f, past 0.7 by %.3f rad\n", GetParam(), t, max_u,
              overshoot);
}

INSTANTIATE_TEST_SUITE_P(Starts, HomingFrom, ::testing::Values(0.0, -2.5, 2.5, 0.69),
                         [](const ::testing::TestParamInfo<double>& p) {
                           return std::string(p.param < 0 ? "minus_" : "plus_") +
                                  std::to_string(static_cast<int>(std::abs(p.param) * 100)) + "crad";
                         });

TEST(Homing, TheReferenceSpeedsUpAndSlowsDownAtTheAccelerationWithTheModelsInputFedForward) {
  // Worked by hand with the defaults (acceleration 2 rad/s^2, feedforward on) and Table 1's model (6):
  // h1 = 0.36, h2 = -0.2, g1 = 3.6, g2 = 0.0288, u_o = 2.5; the joint at rest at 0, target 0.7, 5 ms.
  const auto e = gateway_experiment();
  ASSERT_EQ(e.gateway.homing_acceleration, 2.0);
  ASSERT_TRUE(e.gateway.homing_feedforward);
  Homing h(e.gateway, 0.7, e.plant.pam);
  h.start(0.0);
  // Step 1: speed min(1, 0 + 2 * 0.005, sqrt(2 * 2 * 0.7)) = 0.01, reference 5e-5, its acceleration 2;
  // feedforward (2 - 2.5 * 0.36 * 5e-5 + 0.2 * 0.01) / (3.6 + 0.0288 * 2.5e-9) = 0.556098611;
  // u = 0.556098611 + 8 * 5e-5 + 8 * 2.5e-7 + 1.5 * 0.01.
  EXPECT_NEAR(h.step(0.005, 0.0, 0.0, 0.005), 0.571500611, 1e-9);
  EXPECT_NEAR(h.reference(), 5e-5, 1e-15);
  EXPECT_NEAR(h.reference_velocity(), 0.01, 1e-15);
  EXPECT_NEAR(h.feedforward(), 0.556098611, 1e-9);
  // Step 2: speed 0.02, reference 1.5e-4, integral 2.5e-7 + 7.5e-7.
  EXPECT_NEAR(h.step(0.010, 0.0, 0.0, 0.005), 0.587837167, 1e-9);
  // Up to 1 rad/s in 0.5 s (0.25 rad), on at 1 rad/s to 0.45 rad, down to rest at 0.7 in 0.5 s: there
  // after 1.2 s (1.195 s: it starts slowing down half a step early, v^2 / (2 a) + v T / 2 <= d), at rest.
  double v_max = 0.0, dv_max = 0.0, last_v = h.reference_velocity(), arrived = -1.0;
  for (int k = 3; k <= 400; ++k) {
    h.step(0.005 * k, 0.0, 0.0, 0.005);
    v_max = std::max(v_max, h.reference_velocity());
    dv_max = std::max(dv_max, std::abs(h.reference_velocity() - last_v));
    last_v = h.reference_velocity();
    if (arrived < 0.0 && h.reference() == 0.7) arrived = 0.005 * k;
  }
  EXPECT_DOUBLE_EQ(v_max, 1.0);
  EXPECT_LE(dv_max, 2.0 * 0.005 + 1e-12);
  EXPECT_NEAR(arrived, 1.195, 1e-9);
  EXPECT_DOUBLE_EQ(h.reference_velocity(), 0.0);
  // At rest at the target: the static input of (6), -u_o h1 x1 / (g1 + g2 x1^2) = -0.174316679.
  EXPECT_NEAR(h.feedforward(), -0.174316679, 1e-9);
  // Feedforward off: none.
  auto off = e;
  off.gateway.homing_feedforward = false;
  Homing pid(off.gateway, 0.7, off.plant.pam);
  pid.start(0.0);
  pid.step(0.005, 0.0, 0.0, 0.005);
  EXPECT_EQ(pid.feedforward(), 0.0);
}

TEST(Homing, TheJointAtTheSafeOutputRestsInsideTheValidRange) {
  // The model is open-loop unstable at the preload: left at the safe output (the module's
  // watchdog, a latched fault) the joint runs to an end stop. Lying there must not read as a
  // sensor fault (the valid range contains the stops), and homing must bring it back (above).
  const auto e = gateway_experiment();
  EmulatorOptions o;
  o.x1_start = 0.7;
  EmulatorCore c(emulator_setup(e), o);
  c.advance(20.0);
  std::printf("at the preload for 20 s: x1 = %.3f rad (end stops +-%.1f)\n", c.state().x1, o.end_stop);
  EXPECT_NEAR(std::abs(c.state().x1), o.end_stop, 1e-9);
  EXPECT_GT(c.state().x1, e.gateway.angle_min);
  EXPECT_LT(c.state().x1, e.gateway.angle_max);
}

TEST(Homing, ThePidFollowsAReferenceMovingAtTheHomingSpeed) {
  // Worked by hand: kp 8, ki 8, kd 1.5, speed 1 rad/s, period 5 ms, the joint at rest at 0, target 0.7;
  // the PID alone (no feedforward) and a reference whose speed jumps (acceleration 0).
  auto e = gateway_experiment();
  e.gateway.homing_acceleration = 0.0;
  e.gateway.homing_feedforward = false;
  Homing h(e.gateway, 0.7);
  h.start(0.0);
  // Step 1: reference 0.005, e = 0.005, integral 0.005 * 0.005; u = 8 * 0.005 + 8 * 2.5e-5 + 1.5 * (1 - 0).
  EXPECT_NEAR(h.step(0.005, 0.0, 0.0, 0.005), 1.5402, 1e-12);
  EXPECT_NEAR(h.reference(), 0.005, 1e-15);
  // Step 2: reference 0.010, integral 2.5e-5 + 5e-5; u = 0.08 + 8 * 7.5e-5 + 1.5.
  EXPECT_NEAR(h.step(0.010, 0.0, 0.0, 0.005), 1.5806, 1e-12);
  // The reference gets to the target after 0.7 s and stays there.
  for (int k = 3; k <= 200; ++k) h.step(0.005 * k, 0.0, 0.0, 0.005);
  EXPECT_NEAR(h.reference(), 0.7, 1e-12);
  // Speed 0: a step to the target, as before the reference existed: u = sat(8 * 0.7 + ...) = u_max.
  e.gateway.homing_speed = 0.0;
  Homing step(e.gateway, 0.7);
  step.start(0.0);
  EXPECT_DOUBLE_EQ(step.step(0.005, 0.0, 0.0, 0.005), e.gateway.homing_u_max);
  EXPECT_DOUBLE_EQ(step.reference(), 0.7);
  // A restart takes the reference from the joint again (here at 0.6).
  h.start(2.0);
  h.step(2.005, 0.6, 0.0, 0.005);
  EXPECT_NEAR(h.reference(), 0.605, 1e-12);
}

TEST(Homing, FailsAfterItsTimeoutWhenTheJointDoesNotMove) {
  auto e = gateway_experiment();
  Homing h(e.gateway, 0.7);
  h.start(0.0);
  double t = 0.0;
  while (h.state() == HomingState::Moving && t < 20.0) {
    h.step(t, 0.0, 0.0, 0.005);
    t += 0.005;
  }
  EXPECT_EQ(h.state(), HomingState::Failed);
  EXPECT_NEAR(t, e.gateway.homing_timeout, 0.01);
}

TEST(Gateway, HomesFromAnEndStopThroughTheEmulatedSensorWithoutSwingingAcross) {
  // Where a latched fault leaves the joint (the safe output, open-loop unstable): at an end stop.
  for (const double stop : {-2.5, 2.5}) {
    EmulatorOptions o;
    o.x1_start = stop;
    Rig r(gateway_experiment(), o);
    r.gw->open(r.clock);
    r.gw->start_homing(r.clock);
    const double t0 = r.clock;
    double past = 0.0;
    HomingState s = HomingState::Moving;
    for (int i = 0; i < 4000 && s == HomingState::Moving; ++i) {
      r.tick();
      s = r.gw->home(r.clock);
      past = std::max(past, (stop < 0 ? 1.0 : -1.0) * (r.core->state().x1 - 0.7));
    }
    ASSERT_EQ(s, HomingState::Ready) << "from " << stop << ": " << r.gw->fault();
    // a step to 0.7 (gateway.homing.speed 0) swings into the other stop; the PID alone behind a reference that
    // stops dead, 0.12-0.13 rad past it; with the feedforward and the reference arriving at rest, 0.001
    EXPECT_LT(past, 0.02) << "from " << stop;
    std::printf("from the end stop at %+.1f rad: ready after %.2f s, past 0.7 by %.3f rad\n", stop, r.clock - t0, past);
  }
}

TEST(Gateway, HomesThroughTheEmulatedSensorAndRunsWithClampedSetpoints) {
  Rig r(gateway_experiment());
  r.gw->open(r.clock);
  const double t = r.home();
  ASSERT_GT(t, 0.0) << r.gw->fault();
  EXPECT_NEAR(r.core->state().x1, 0.7, r.e.gateway.homing_tolerance + 0.01);
  r.gw->begin_run(r.clock);
  r.core->take_record();
  for (int k = 0; k < 30; ++k) {
    r.tick();
    ASSERT_TRUE(r.gw->apply(12.0, -3.0, r.clock)) << r.gw->fault();  // both outside 0..10 V
  }
  EXPECT_EQ(r.gw->counters().clamped, 30u);
  for (const auto& w : r.core->record()) EXPECT_TRUE(w.in_range);
  EXPECT_NEAR(r.core->u_l(), 10.0, 1e-3);
  EXPECT_NEAR(r.core->u_r(), 0.0, 1e-3);
  // The velocity estimate follows the joint pushed to one side.
  EXPECT_NEAR(r.gw->state().x2, r.core->state().x2, 0.1 + 0.1 * std::abs(r.core->state().x2));
}

// A noiseless rig, homed and running, the joint pushed to one side for 200 periods (it speeds up);
// `before(k, r)` runs before the k-th reading and returns how late that reading is taken. The worst
// |estimated - true velocity| over the readings [from, from + 10), and the fastest true velocity there.
struct Push {
  double worst = 0.0, speed = 0.0;
};
template <class Before>
void push_joint(const config::Experiment& e, int from, Before before, Push* out) {
  EmulatorOptions o;
  o.noise = 0.0;
  Rig r(e, o);
  r.gw->open(r.clock);
  ASSERT_GT(r.home(), 0.0);
  r.gw->begin_run(r.clock);
  for (int k = 0; k < 200; ++k) {
    r.tick();
    r.gw->output(3.2, 1.8, r.clock);
    const double late = before(k, r);
    ASSERT_TRUE(r.gw->measure(r.clock + late)) << r.gw->fault();
    if (k >= from && k < from + 10) {
      out->worst = std::max(out->worst, std::abs(r.gw->state().x2 - r.core->state().x2));
      out->speed = std::max(out->speed, std::abs(r.core->state().x2));
    }
  }
}

TEST(Gateway, ReadingsAreTimedByTheModulesSequenceCounterNotByWhenTheReplyCame) {
  // A reply that reaches the gateway 10 ms after the module sampled (a queue, a preempted
  // process): timed by the gateway's clock the velocity estimate jumps; timed by the counter not.
  Push p[2];
  for (int by_counter = 0; by_counter < 2; ++by_counter) {
    auto e = gateway_experiment();
    if (!by_counter) e.gateway.sequence_period = 0.0;
    push_joint(
        e, 150, [](int k, Rig&) { return k == 150 ? 0.010 : 0.0; }, &p[by_counter]);
    if (HasFatalFailure()) return;
  }
  std::printf("velocity error after a reply 10 ms late: timed by the clock %.3f rad/s, by the counter %.3f rad/s\n",
              p[0].worst, p[1].worst);
  EXPECT_LT(p[1].worst, 0.1);
  EXPECT_GT(p[0].worst, 2 * p[1].worst);
}

TEST(Gateway, ReadingsThatFailedDoNotCountTwiceInTheVelocityEstimate) {
  // The module does not answer for 4 periods (20 ms, under gateway.stale_time): the gateway predicts
  // meanwhile; the next reading, timed by the counter, spans the whole gap, and the prediction made for
  // it must not be counted again. It was: the estimate was off by 2.25 rad/s here, and on the
  // emulated rig the law's s went far outside its boundary layer and the valves got 0 and 8.2 V.
  // Against the same run without the gap (the filter's own lag while the joint accelerates).
  Push p[2];
  for (int gap = 0; gap < 2; ++gap) {
    push_joint(
        gateway_experiment(), 154,
        [gap](int k, Rig& r) {
          if (gap && k == 150) r.core->set_fault(EmuFault::Dropout, 0, r.clock);
          if (gap && k == 154) r.core->set_fault(EmuFault::None, 0, r.clock);
          return 0.0;
        },
        &p[gap]);
    if (HasFatalFailure()) return;
  }
  std::printf("velocity error after 4 failed readings: %.3f rad/s (without them %.3f; the joint at %.3f rad/s)\n",
              p[1].worst, p[0].worst, p[1].speed);
  EXPECT_GT(p[1].speed, 1.0);  // the joint moves: a double count would show
  EXPECT_LT(p[1].worst, p[0].worst + 0.1);
  EXPECT_LT(p[1].worst, 0.05 * p[1].speed);
}

class SensorFaults : public ::testing::TestWithParam<EmuFault> {};

TEST_P(SensorFaults, GoSafeLatchAndNeedAClear) {
  auto e = gateway_experiment();
  e.gateway.stuck_time = 0.2;
  EmulatorOptions o;
  o.noise = 0.0;  // so that "stuck" cannot be told from noise by the emulator's own doing
  Rig r(e, o);
  r.gw->open(r.clock);
  ASSERT_GT(r.home(), 0.0);
  r.gw->begin_run(r.clock);
  for (int k = 0; k < 20; ++k) {
    r.tick();
    ASSERT_TRUE(r.gw->apply(2.5 + 0.5 * std::sin(0.1 * k), 2.5 - 0.5 * std::sin(0.1 * k), r.clock));
  }
  r.core->set_fault(GetParam(), 0, r.clock);
  const double injected = r.clock;
  int k = 0;
  while (r.gw->apply(3.5, 1.5, r.clock) && k < 400) {
    r.tick();
    ++k;
  }
  ASSERT_TRUE(r.gw->faulted()) << emu_fault_name(GetParam());
  const double took = r.clock - injected;
  std::printf("%s: fault after %.3f s: %s\n", emu_fault_name(GetParam()), took, r.gw->fault().c_str());
  // Stated times: at once for a bad value, stale_time for stale data, stuck_time for a stuck sensor.
  const double limit = GetParam() == EmuFault::Stuck ? e.gateway.stuck_time : e.gateway.stale_time;
  EXPECT_LE(took, limit + 2 * e.trial.period);
  // The safe output is the last thing written (unless the link itself is down), and it holds.
  if (GetParam() != EmuFault::Dropout) {
    EXPECT_NEAR(r.core->u_l(), safe_volts(e.gateway, e.plant.pam.u_o), 1e-3);  // gateway.safe_output: vent, 0 V
    EXPECT_NEAR(r.core->u_r(), safe_volts(e.gateway, e.plant.pam.u_o), 1e-3);
  }
  EXPECT_FALSE(r.gw->apply(5.0, 0.0, r.clock));  // latched
  r.core->set_fault(EmuFault::None, 0, r.clock);
  r.tick();
  EXPECT_FALSE(r.gw->apply(5.0, 0.0, r.clock));  // still latched after the sensor recovered
  r.gw->clear_fault(r.clock);
  EXPECT_FALSE(r.gw->faulted());
  EXPECT_GT(r.home(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Each, SensorFaults,
                         ::testing::Values(EmuFault::Stuck, EmuFault::Dropout, EmuFault::Jump, EmuFault::OutOfRange,
                                           EmuFault::Nan, EmuFault::Stale),
                         [](const ::testing::TestParamInfo<EmuFault>& p) {
                           std::string n = emu_fault_name(p.param);
                           for (auto& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

TEST(Gateway, WrongRegisterMapOrScalingIsAClearStartUpError) {
  auto e = gateway_experiment();
  EmulatorCore core(emulator_setup(e), {});
  double clock = 0.0;
  auto wrong = e;
  wrong.gateway.angle_register = 40;
  Gateway a(gateway_setup(wrong), std::make_unique<test::EmulatorDriver>(core, wrong.gateway, clock));
  try {
    a.open(0.0);
    FAIL() << "opened with a wrong map";
  } catch (const RigError& err) {
    EXPECT_NE(std::string(err.what()).find("gateway.angle_register"), std::string::npos) << err.what();
  }
  auto scaled = e;
  scaled.gateway.angle_offset = 5.0;  // the angle reads 5 rad: outside the valid range
  Gateway b(gateway_setup(scaled), std::make_unique<test::EmulatorDriver>(core, scaled.gateway, clock));
  try {
    b.open(0.0);
    FAIL() << "opened with a wrong scaling";
  } catch (const RigError& err) {
    EXPECT_NE(std::string(err.what()).find("gateway.angle_offset"), std::string::npos) << err.what();
  }
}

TEST(Gateway, VentSafeOutputWritesZeroVolts) {
  auto e = gateway_experiment();
  e.gateway.safe_output = "vent";
  Rig r(e);
  r.gw->open(r.clock);
  r.tick();
  r.gw->apply(6.0, 1.0, r.clock);
  r.gw->safe_output();
  EXPECT_NEAR(r.core->u_l(), 0.0, 1e-9);
  EXPECT_NEAR(r.core->u_r(), 0.0, 1e-9);
}

}  // namespace
}  // namespace pam::rig
