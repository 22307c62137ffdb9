// pam-plant's core apart from DDS: the trial lifecycle, lockstep and realtime commands, what is
// dropped or clamped, the watchdog and the state fault; and lockstep = pam-sim, bit for bit.
// (Over 15 KB: one case per rule of the core, and the bit-for-bit comparison with pam-sim.)
#include "services/plant/plant_core.hpp"

#include <gtest/gtest.h>

#include "support/metrics_expect.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "math/law_factory.hpp"
#include "math/pam_plant.hpp"
#include "services/controller/controller_core.hpp"
#include "services/plant/backend_registry.hpp"
#include "services/plant/sim_backend.hpp"
#include "sim/sim_runner.hpp"

namespace pam::services {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// 1 ms at 0.1 ms: 10 samples.
config::Experiment ten_samples(std::vector<std::string> extra = {}) {
  std::vector<std::string> o{"trial.duration=0.001", "trial.period=0.0001"};
  o.insert(o.end(), extra.begin(), extra.end());
  return config::load_experiment("", o);
}

void expect_state(const math::PlantState& a, const math::PlantState& b) {
  EXPECT_EQ(a.x1, b.x1);
  EXPECT_EQ(a.x2, b.x2);
}

// The plant service over the simulation, and a bare PamPlant to compare with.
struct Rig {
  explicit Rig(const config::Experiment& experiment)
      : e(experiment), backend(e.plant), core(backend, e), ref(e.plant) {}
  config::Experiment e;
  SimBackend backend;
  PlantCore core;
  math::PamPlant ref;
};

TEST(PlantCore, IsIdleBeforeTheFirstStart) {
  Rig r(ten_samples());
  EXPECT_EQ(r.core.mode(), PlantMode::Idle);
  EXPECT_EQ(r.core.samples_total(), 10u);
  EXPECT_FALSE(r.core.command({0, 0, 2.5, 2.5}, 0.0));
  EXPECT_EQ(r.core.counters().dropped, 1u);
}

TEST(PlantCore, MakeBackendGivesTheSimulation) {
  const auto e = ten_samples();
  const auto b = make_backend(e);
  ASSERT_TRUE(b);
  EXPECT_STREQ(b->name(), "sim");
}

TEST(PlantCore, StartRunsAtSampleZeroFromTheInitialStateOfTheIteration) {
  Rig r(ten_samples());
  r.core.start(3, 7, 1.0);
  r.ref.reset(7, 3);
  EXPECT_EQ(r.core.mode(), PlantMode::Running);
  EXPECT_EQ(r.core.iteration(), 3u);
  EXPECT_EQ(r.core.sample(), 0u);
  EXPECT_EQ(r.core.time(), 0.0);
  EXPECT_EQ(r.core.safe_reason(), SafeReason::None);
  expect_state(r.core.state(), r.ref.state());
  // Another iteration of the same run starts elsewhere.
  math::PamPlant other(r.e.plant);
  other.reset(7, 4);
  EXPECT_NE(r.core.state().x1, other.state().x1);
}

TEST(PlantCore, CommandForTheCurrentSampleIsAppliedAndAdvances) {
  Rig r(ten_samples());
  r.core.start(1, 1, 0.0);
  r.ref.reset(1, 1);
  ASSERT_TRUE(r.core.command({1, 0, 3.0, 2.0}, 0.0));
  r.ref.step(3.0, 2.0, 1e-4, 0);
  EXPECT_EQ(r.core.sample(), 1u);
  EXPECT_DOUBLE_EQ(r.core.time(), 1e-4);
  expect_state(r.core.state(), r.ref.state());
  ASSERT_TRUE(r.core.command({1, 1, 1.0, 4.0}, 0.0));
  r.ref.step(1.0, 4.0, 1e-4, 1);
  EXPECT_EQ(r.core.sample(), 2u);
  expect_state(r.core.state(), r.ref.state());
  EXPECT_EQ(r.core.counters().dropped, 0u);
  EXPECT_EQ(r.core.counters().clipped, 0u);
  EXPECT_EQ(r.core.counters().late, 0u);
}

TEST(PlantCore, IsDoneAfterTheLastSampleAndDropsWhatComesAfter) {
  Rig r(ten_samples());
  r.core.start(1, 1, 0.0);
  for (std::uint64_t n = 0; n < 10; ++n) {
    EXPECT_EQ(r.core.mode(), PlantMode::Running) << "sample " << n;
    ASSERT_TRUE(r.core.command({1, n, 2.5, 2.5}, 0.0));
  }
  EXPECT_EQ(r.core.mode(), PlantMode::Done);
  EXPECT_EQ(r.core.sample(), 10u);
  EXPECT_FALSE(r.core.command({1, 10, 2.5, 2.5}, 0.0));
  EXPECT_EQ(r.core.sample(), 10u);
  EXPECT_EQ(r.core.counters().dropped, 1u);
  // Done is not a safe event, and the watchdog no longer runs.
  EXPECT_FALSE(r.core.watchdog(100.0));
  EXPECT_EQ(r.core.counters().safe_events, 0u);
  r.core.finish();
  EXPECT_EQ(r.core.mode(), PlantMode::Finished);
}

TEST(PlantCore, CommandForAnotherIterationIsDroppedAndDoesNotAdvance) {
  Rig r(ten_samples());
  r.core.start(2, 1, 0.0);
  const auto before = r.core.state();
  EXPECT_FALSE(r.core.command({1, 0, 3.0, 2.0}, 0.0));
  EXPECT_FALSE(r.core.command({3, 0, 3.0, 2.0}, 0.0));
  EXPECT_EQ(r.core.counters().dropped, 2u);
  EXPECT_EQ(r.core.sample(), 0u);
  expect_state(r.core.state(), before);
}

TEST(PlantCore, DuplicateAndFutureSamplesAreDroppedAndDoNotAdvance) {
  Rig r(ten_samples());
  r.core.start(1, 1, 0.0);
  ASSERT_TRUE(r.core.command({1, 0, 3.0, 2.0}, 0.0));
  const auto after_first = r.core.state();
  EXPECT_FALSE(r.core.command({1, 0, 3.0, 2.0}, 0.0));  // duplicate
  EXPECT_FALSE(r.core.command({1, 2, 3.0, 2.0}, 0.0));  // from the future
  EXPECT_EQ(r.core.counters().dropped, 2u);
  EXPECT_EQ(r.core.sample(), 1u);
  expect_state(r.core.state(), after_first);
  EXPECT_TRUE(r.core.command({1, 1, 3.0, 2.0}, 0.0));
  EXPECT_EQ(r.core.sample(), 2u);
}

TEST(PlantCore, NonFiniteVoltagesAreDroppedAndDoNotAdvance) {
  Rig r(ten_samples());
  r.core.start(1, 1, 0.0);
  const auto before = r.core.state();
  EXPECT_FALSE(r.core.command({1, 0, kNaN, 2.5}, 0.0));
  EXPECT_FALSE(r.core.command({1, 0, 2.5, kNaN}, 0.0));
  EXPECT_FALSE(r.core.command({1, 0, std::numeric_limits<double>::infinity(), 2.5}, 0.0));
  EXPECT_EQ(r.core.counters().dropped, 3u);
  EXPECT_EQ(r.core.counters().clipped, 0u);
  EXPECT_EQ(r.core.sample(), 0u);
  EXPECT_EQ(r.core.mode(), PlantMode::Running);
  expect_state(r.core.state(), before);
}

TEST(PlantCore, VoltagesOutsideTheValveRangeAreClampedAndCounted) {
  Rig r(ten_samples());
  ASSERT_EQ(r.e.plant.valves.v_min, 0.0);
  ASSERT_EQ(r.e.plant.valves.v_max, 10.0);
  r.core.start(1, 1, 0.0);
  r.ref.reset(1, 1);
  ASSERT_TRUE(r.core.command({1, 0, 12.0, -1.0}, 0.0));  // both out: one clipped command
  r.ref.step(10.0, 0.0, 1e-4, 0);
  expect_state(r.core.state(), r.ref.state());
  EXPECT_EQ(r.core.counters().clipped, 1u);
  ASSERT_TRUE(r.core.command({1, 1, 5.0, 10.5}, 0.0));  // one out
  r.ref.step(5.0, 10.0, 1e-4, 1);
  expect_state(r.core.state(), r.ref.state());
  EXPECT_EQ(r.core.counters().clipped, 2u);
  ASSERT_TRUE(r.core.command({1, 2, 0.0, 10.0}, 0.0));  // at the limits: not clipped
  r.ref.step(0.0, 10.0, 1e-4, 2);
  expect_state(r.core.state(), r.ref.state());
  EXPECT_EQ(r.core.counters().clipped, 2u);
  EXPECT_EQ(r.core.counters().dropped, 0u);
}

TEST(PlantCore, LockstepWatchdogDeadlineIsHalfASecondByDefault) {
  Rig r(ten_samples());
  EXPECT_EQ(r.core.deadline(), 0.5);
}

TEST(PlantCore, WatchdogDoesNotTripBeforeTheDeadline) {
  Rig r(ten_samples());
  r.core.start(1, 1, 10.0);
  EXPECT_FALSE(r.core.watchdog(10.25));
  EXPECT_FALSE(r.core.watchdog(10.49));
  EXPECT_EQ(r.core.mode(), PlantMode::Running);
  EXPECT_EQ(r.core.counters().safe_events, 0u);
}

TEST(PlantCore, WatchdogTripsAfterTheDeadlineAndGoesSafe) {
  Rig r(ten_samples());
  r.core.start(1, 1, 10.0);
  EXPECT_TRUE(r.core.watchdog(10.6));
  EXPECT_EQ(r.core.mode(), PlantMode::Safe);
  EXPECT_EQ(r.core.safe_reason(), SafeReason::Watchdog);
  EXPECT_EQ(r.core.counters().safe_events, 1u);
  EXPECT_FALSE(r.core.reason().empty());
  // Once safe it stays so: no second trip, commands dropped.
  EXPECT_FALSE(r.core.watchdog(20.0));
  EXPECT_EQ(r.core.counters().safe_events, 1u);
  EXPECT_FALSE(r.core.command({1, 0, 2.5, 2.5}, 20.0));
  EXPECT_EQ(r.core.sample(), 0u);
}

TEST(PlantCore, AValidCommandRearmsTheWatchdog) {
  Rig r(ten_samples());
  r.core.start(1, 1, 10.0);
  ASSERT_TRUE(r.core.command({1, 0, 2.5, 2.5}, 10.4));
  EXPECT_FALSE(r.core.watchdog(10.8));  // 0.4 s after the command
  EXPECT_TRUE(r.core.watchdog(11.0));   // 0.6 s after it
}

TEST(PlantCore, ADroppedCommandDoesNotRearmTheWatchdog) {
  Rig r(ten_samples());
  r.core.start(1, 1, 10.0);
  EXPECT_FALSE(r.core.command({1, 5, 2.5, 2.5}, 10.4));
  EXPECT_TRUE(r.core.watchdog(10.6));
}

TEST(PlantCore, PlantWatchdogOverridesTheDeadline) {
  Rig r(ten_samples({"plant.watchdog=0.05"}));
  EXPECT_EQ(r.core.deadline(), 0.05);
  r.core.start(1, 1, 0.0);
  EXPECT_FALSE(r.core.watchdog(0.04));
  EXPECT_TRUE(r.core.watchdog(0.06));
  EXPECT_EQ(r.core.safe_reason(), SafeReason::Watchdog);
}

TEST(PlantCore, StartStateBeyondTheLimitsIsAStateFault) {
  Rig r(ten_samples({"plant.x1_limit=0.01"}));
  r.core.start(1, 1, 0.0);
  EXPECT_EQ(r.core.mode(), PlantMode::Safe);
  EXPECT_EQ(r.core.safe_reason(), SafeReason::StateFault);
  EXPECT_EQ(r.core.counters().safe_events, 1u);
  EXPECT_FALSE(r.core.command({1, 0, 2.5, 2.5}, 0.0));
  EXPECT_EQ(r.core.sample(), 0u);
}

TEST(PlantCore, StateLeavingTheLimitsDuringTheTrialIsAStateFault) {
  // Pick a push that makes |x2| grow in one period, and put the x2 limit halfway.
  config::Experiment e = ten_samples();
  math::PamPlant probe(e.plant);
  probe.reset(1, 1);
  const double x2_0 = std::abs(probe.state().x2);
  double u_l = 10.0, u_r = 0.0;
  probe.step(u_l, u_r, 1e-4, 0);
  double x2_1 = std::abs(probe.state().x2);
  if (x2_1 <= x2_0) {
    std::swap(u_l, u_r);
    probe.reset(1, 1);
    probe.step(u_l, u_r, 1e-4, 0);
    x2_1 = std::abs(probe.state().x2);
  }
  ASSERT_GT(x2_1, x2_0);
  e.plant.x2_limit = 0.5 * (x2_0 + x2_1);

  Rig r(e);
  r.core.start(1, 1, 0.0);
  ASSERT_EQ(r.core.mode(), PlantMode::Running);
  EXPECT_TRUE(r.core.command({1, 0, u_l, u_r}, 0.0));
  EXPECT_EQ(r.core.mode(), PlantMode::Safe);
  EXPECT_EQ(r.core.safe_reason(), SafeReason::StateFault);
  EXPECT_EQ(r.core.counters().safe_events, 1u);
  EXPECT_NE(r.core.reason().find("sample 1"), std::string::npos) << r.core.reason();
}

TEST(PlantCore, AbortGoesSafeAndAStartRunsAgain) {
  Rig r(ten_samples());
  r.core.start(1, 1, 0.0);
  ASSERT_TRUE(r.core.command({1, 0, 2.5, 2.5}, 0.0));
  r.core.abort(SafeReason::Aborted, "operator stop");
  EXPECT_EQ(r.core.mode(), PlantMode::Safe);
  EXPECT_EQ(r.core.safe_reason(), SafeReason::Aborted);
  EXPECT_EQ(r.core.reason(), "operator stop");
  EXPECT_EQ(r.core.counters().safe_events, 1u);
  r.core.start(1, 1, 1.0);  // the rerun
  r.ref.reset(1, 1);
  EXPECT_EQ(r.core.mode(), PlantMode::Running);
  EXPECT_EQ(r.core.safe_reason(), SafeReason::None);
  EXPECT_TRUE(r.core.reason().empty());
  EXPECT_EQ(r.core.sample(), 0u);
  expect_state(r.core.state(), r.ref.state());
  EXPECT_EQ(r.core.counters().safe_events, 1u);  // counters survive the restart
}

TEST(PlantCore, RealtimeWatchdogDeadlineIsFivePeriods) {
  Rig r(ten_samples({"plant.clock=realtime"}));
  EXPECT_DOUBLE_EQ(r.core.deadline(), 5e-4);
}

TEST(PlantCore, RealtimeTickAppliesTheOfferedCommand) {
  Rig r(ten_samples({"plant.clock=realtime"}));
  r.core.start(1, 1, 0.0);
  r.ref.reset(1, 1);
  ASSERT_TRUE(r.core.offer({1, 0, 3.0, 2.0}, 0.0));
  EXPECT_EQ(r.core.sample(), 0u);  // an offer alone does not move the plant
  ASSERT_TRUE(r.core.tick(0.0));
  r.ref.step(3.0, 2.0, 1e-4, 0);
  EXPECT_EQ(r.core.sample(), 1u);
  expect_state(r.core.state(), r.ref.state());
  EXPECT_EQ(r.core.counters().late, 0u);
}

TEST(PlantCore, RealtimeTickWithoutACommandForTheSampleIsLateAndHoldsThePrevious) {
  Rig r(ten_samples({"plant.clock=realtime"}));
  r.core.start(1, 1, 0.0);
  r.ref.reset(1, 1);
  ASSERT_TRUE(r.core.offer({1, 0, 3.0, 2.0}, 0.0));
  ASSERT_TRUE(r.core.tick(0.0));
  r.ref.step(3.0, 2.0, 1e-4, 0);
  ASSERT_TRUE(r.core.tick(1e-4));  // nothing for sample 1
  r.ref.step(3.0, 2.0, 1e-4, 1);
  EXPECT_EQ(r.core.counters().late, 1u);
  EXPECT_EQ(r.core.sample(), 2u);
  expect_state(r.core.state(), r.ref.state());
}

TEST(PlantCore, RealtimeTickWithNoCommandYetAppliesThePreload) {
  Rig r(ten_samples({"plant.clock=realtime"}));
  const double u_o = r.e.plant.pam.u_o;
  r.core.start(1, 1, 0.0);
  r.ref.reset(1, 1);
  ASSERT_TRUE(r.core.tick(0.0));
  r.ref.step(u_o, u_o, 1e-4, 0);
  EXPECT_EQ(r.core.counters().late, 1u);
  expect_state(r.core.state(), r.ref.state());
}

TEST(PlantCore, RealtimeAcceptsTheCommandOfThePreviousSampleButCountsItLate) {
  Rig r(ten_samples({"plant.clock=realtime"}));
  r.core.start(1, 1, 0.0);
  r.ref.reset(1, 1);
  ASSERT_TRUE(r.core.tick(0.0));  // preload, late
  r.ref.step(r.e.plant.pam.u_o, r.e.plant.pam.u_o, 1e-4, 0);
  ASSERT_TRUE(r.core.offer({1, 0, 4.0, 1.0}, 1e-4));  // the answer to sample 0, one period late
  ASSERT_TRUE(r.core.tick(1e-4));
  r.ref.step(4.0, 1.0, 1e-4, 1);
  EXPECT_EQ(r.core.counters().late, 2u);
  EXPECT_EQ(r.core.counters().dropped, 0u);
  expect_state(r.core.state(), r.ref.state());
}

TEST(PlantCore, RealtimeDropsStaleFutureAndNonFiniteOffers) {
  Rig r(ten_samples({"plant.clock=realtime"}));
  r.core.start(1, 1, 0.0);
  r.ref.reset(1, 1);
  ASSERT_TRUE(r.core.offer({1, 0, 3.0, 2.0}, 0.0));
  ASSERT_TRUE(r.core.tick(0.0));
  ASSERT_TRUE(r.core.offer({1, 1, 3.0, 2.0}, 0.0));
  ASSERT_TRUE(r.core.tick(0.0));
  r.ref.step(3.0, 2.0, 1e-4, 0);
  r.ref.step(3.0, 2.0, 1e-4, 1);
  ASSERT_EQ(r.core.sample(), 2u);
  EXPECT_FALSE(r.core.offer({1, 0, 9.0, 1.0}, 0.0));   // two samples old
  EXPECT_FALSE(r.core.offer({1, 3, 9.0, 1.0}, 0.0));   // from the future
  EXPECT_FALSE(r.core.offer({2, 2, 9.0, 1.0}, 0.0));   // another iteration
  EXPECT_FALSE(r.core.offer({1, 2, kNaN, 1.0}, 0.0));  // not finite
  EXPECT_EQ(r.core.counters().dropped, 4u);
  ASSERT_TRUE(r.core.tick(0.0));  // still the command of sample 1
  r.ref.step(3.0, 2.0, 1e-4, 2);
  expect_state(r.core.state(), r.ref.state());
  EXPECT_EQ(r.core.counters().late, 1u);
}

TEST(PlantCore, RealtimeRunsToDoneAndTicksNoMore) {
  Rig r(ten_samples({"plant.clock=realtime"}));
  r.core.start(1, 1, 0.0);
  for (std::uint64_t n = 0; n < 10; ++n) {
    ASSERT_TRUE(r.core.offer({1, n, 2.5, 2.5}, 0.0));
    ASSERT_TRUE(r.core.tick(0.0));
  }
  EXPECT_EQ(r.core.mode(), PlantMode::Done);
  EXPECT_FALSE(r.core.tick(0.0));
  EXPECT_EQ(r.core.sample(), 10u);
  EXPECT_EQ(r.core.counters().late, 0u);
}

using testing_support::expect_same_metrics;

// The distributed loop, in one thread: plant service and controller, sample by sample, against
// pam-sim's runner on the same experiment.
class LockstepEquivalence : public ::testing::TestWithParam<const char*> {};

TEST_P(LockstepEquivalence, PlantDrivenByTheControllerGivesTheMetricsOfSimRunner) {
  const config::Experiment e = config::load_experiment(
      "", {"trial.duration=0.02", "trial.period=0.0001", "trial.iterations=2", std::string("law.name=") + GetParam()});
  ASSERT_EQ(e.trial.samples(), 200u);

  const auto reference = config::make_reference(e);
  const auto law = math::make_law(e.law);
  sim::SimRunner runner(e.plant, *law, *reference, e.trial, e.metrics_params());
  const std::vector<sim::IterationResult> expected = runner.run(nullptr);
  ASSERT_EQ(expected.size(), 2u);
  ASSERT_FALSE(expected[0].diverged);
  ASSERT_FALSE(expected[1].diverged);

  SimBackend backend(e.plant);
  PlantCore plant(backend, e);
  ControllerCore controller(e);
  for (std::uint32_t k = 1; k <= 2; ++k) {
    plant.start(k, e.trial.seed, 0.0);
    controller.begin(k);
    for (std::uint64_t n = 0; n < controller.samples(); ++n) {
      ASSERT_EQ(plant.mode(), PlantMode::Running) << "iteration " << k << " sample " << n;
      ASSERT_EQ(plant.sample(), n);
      const sim::ControlSample c = controller.step(n, plant.state());
      ASSERT_TRUE(plant.command({k, n, c.valves.u_l, c.valves.u_r}, 0.0));
    }
    EXPECT_EQ(plant.mode(), PlantMode::Done);
    const math::IterationMetrics m = controller.finish();
    SCOPED_TRACE("iteration " + std::to_string(k));
    expect_same_metrics(m, expected[k - 1].metrics);
    controller.advance();
  }
  EXPECT_EQ(controller.previous(), runner.profile());
  EXPECT_EQ(plant.counters().dropped, 0u);
  EXPECT_EQ(plant.counters().clipped, 0u);  // the controller sends voltages already in range
  EXPECT_EQ(plant.counters().safe_events, 0u);
}

INSTANTIATE_TEST_SUITE_P(Laws, LockstepEquivalence, ::testing::Values("blf", "unconstrained", "fixed-layer", "pd-ilc"),
                         testing_support::law_param_name);

}  // namespace
}  // namespace pam::services

namespace pam::services {
namespace {

// A command from a stale or second controller (another session) is dropped even when its
// iteration and sample are right.
TEST(PlantCoreSession, DropsACommandOfAnotherSession) {
  const config::Experiment e = config::load_experiment("", {"trial.duration=0.001", "trial.period=0.0001"});
  SimBackend backend(e.plant);
  PlantCore core(backend, e);
  core.start(1, 7, 0.0, 42);
  EXPECT_FALSE(core.command({1, 0, 2.5, 2.5, 41}, 0.0));
  EXPECT_EQ(core.sample(), 0u);
  EXPECT_EQ(core.counters().dropped, 1u);
  EXPECT_TRUE(core.command({1, 0, 2.5, 2.5, 42}, 0.0));
  EXPECT_EQ(core.sample(), 1u);
}

}  // namespace
}  // namespace pam::services
