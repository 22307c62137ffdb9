// pam-plant's service loop apart from DDS, against a recording port and a test clock (the `now`
// passed in): trial commands once per request, lockstep answers to Done, abort, finish, the
// watchdog, the operator's clear-fault, realtime ticks and late counts, homing, a lost state sent
// again after 0.1 s, the status once a second, and the log lines that scripts read.
// (Over 15 KB: one case per behaviour of the loop; the fixtures are in plant_service_fixtures.hpp.)
#include "services/plant/plant_service.hpp"

#include <gtest/gtest.h>

#include <string>

#include "math/pam_plant.hpp"
#include "plant_service_fixtures.hpp"

namespace pam::services {
namespace {

using namespace plant_test;  // NOLINT: the fixtures of this file

TEST(PlantService, OpenPublishesTheFirstStatusIdle) {
  SimRig r(ten_samples());
  ASSERT_TRUE(r.service.open(0.0));
  ASSERT_EQ(r.port.statuses.size(), 1u);
  EXPECT_EQ(r.port.status().state(), msg::PLANT_IDLE);
  EXPECT_EQ(r.port.status().samples_total(), 10u);
  EXPECT_EQ(r.port.status().request_id(), 0u);
  EXPECT_TRUE(r.port.states.empty());
}

TEST(PlantService, ABackendThatFailsToOpenIsAHealthFaultAndNothingRuns) {
  FakeRig r(ten_samples());
  r.backend.open_error = "gateway: cannot connect to 127.0.0.1:1502";
  EXPECT_FALSE(r.service.open(0.0));
  ASSERT_EQ(r.port.record.faults.size(), 1u);
  EXPECT_EQ(r.port.record.faults[0], "gateway: cannot connect to 127.0.0.1:1502");
  EXPECT_TRUE(r.port.statuses.empty());
}

TEST(PlantService, LockstepStartThenEachCommandAnsweredByTheNextStateUntilDone) {
  SimRig r(ten_samples());
  LogCapture log;
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START, 3, 7)), 0.0);
  ASSERT_EQ(r.port.statuses.size(), 2u);
  EXPECT_EQ(r.port.status().state(), msg::PLANT_RUNNING);
  EXPECT_EQ(r.port.status().request_id(), 1u);
  EXPECT_EQ(r.port.status().iteration(), 3u);
  ASSERT_EQ(r.port.states.size(), 1u);  // the state of sample 0 at once
  r.service.report(0.0);                // Idle -> Running: the status again
  EXPECT_EQ(r.port.statuses.size(), 3u);

  math::PamPlant ref(r.e.plant);
  ref.reset(7, 3);
  for (std::uint64_t n = 0; n < 10; ++n) {
    const msg::PlantState& s = r.port.states.back();
    ASSERT_EQ(r.port.states.size(), n + 1);
    EXPECT_EQ(s.iteration(), 3u);
    EXPECT_EQ(s.sample(), n);
    EXPECT_DOUBLE_EQ(s.t(), static_cast<double>(n) * kPeriod);
    EXPECT_EQ(s.x1(), ref.state().x1) << "sample " << n;
    EXPECT_EQ(s.x2(), ref.state().x2) << "sample " << n;
    EXPECT_EQ(s.flags(), 0u);
    const double u_l = 2.5 + 0.1 * static_cast<double>(n);
    r.service.on_command(wire::from_wire(command(1, 3, n, u_l, 2.0)), 0.001 * static_cast<double>(n));
    ref.step(u_l, 2.0, kPeriod, n);
    r.service.report(0.001 * static_cast<double>(n));
  }
  EXPECT_EQ(r.port.states.size(), 10u);  // no state after the last sample
  EXPECT_EQ(r.port.status().state(), msg::PLANT_DONE);
  EXPECT_EQ(r.port.status().samples_done(), 10u);
  EXPECT_EQ(r.port.status().dropped_commands(), 0u);
  EXPECT_EQ(r.port.statuses.size(), 4u);  // one more, on Done
  EXPECT_EQ(r.backend.state().x1, ref.state().x1);
  EXPECT_NE(log.text().find("info: iteration 3 started (request 1)\n"), std::string::npos) << log.text();
  EXPECT_NE(log.text().find("info: iteration 3 done (10 samples)\n"), std::string::npos) << log.text();
}

TEST(PlantService, ACommandOfAnotherSessionOrSampleIsDroppedAndNoStateGoesOut) {
  SimRig r(ten_samples());
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(5, msg::TRIAL_START)), 0.0);
  r.service.on_command(wire::from_wire(command(4, 1, 0)), 0.0);  // a stale controller
  r.service.on_command(wire::from_wire(command(5, 1, 1)), 0.0);  // from the future
  EXPECT_EQ(r.port.states.size(), 1u);
  EXPECT_EQ(r.service.core().counters().dropped, 2u);
  EXPECT_EQ(r.service.core().counters().dropped_session, 1u);
  EXPECT_EQ(r.service.core().counters().dropped_future, 1u);
  r.service.on_command(wire::from_wire(command(5, 1, 0)), 0.0);
  EXPECT_EQ(r.port.states.size(), 2u);
  r.service.on_command(wire::from_wire(command(5, 1, 0)), 0.0);  // answered already: a duplicate
  EXPECT_EQ(r.port.states.size(), 2u);
  EXPECT_EQ(r.service.core().counters().dropped_duplicate, 1u);
  EXPECT_EQ(r.service.core().counters().dropped, 3u);
}

TEST(PlantService, ARepeatedTrialCommandIsIgnored) {
  SimRig r(ten_samples());
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 0.0);
  for (std::uint64_t n = 0; n < 3; ++n) r.service.on_command(wire::from_wire(command(1, 1, n)), 0.0);
  r.service.report(0.0);
  const std::size_t statuses = r.port.statuses.size(), states = r.port.states.size();
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 0.01);  // the same request again (a latched sample)
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_ABORT)), 0.01);  // same id: not a new request either
  EXPECT_EQ(r.service.core().sample(), 3u);
  EXPECT_EQ(r.service.core().mode(), PlantMode::Running);
  EXPECT_EQ(r.port.statuses.size(), statuses);
  EXPECT_EQ(r.port.states.size(), states);
  r.service.on_trial(wire::from_wire(trial(2, msg::TRIAL_START)), 0.02);  // a new request restarts
  EXPECT_EQ(r.service.core().sample(), 0u);
  EXPECT_EQ(r.port.status().request_id(), 2u);
  EXPECT_EQ(r.port.states.back().sample(), 0u);
}

TEST(PlantService, AbortGoesSafeWithReasonAbortedAndAHealthFault) {
  SimRig r(ten_samples());
  LogCapture log;
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START, 2)), 0.0);
  r.service.on_command(wire::from_wire(command(1, 2, 0)), 0.0);
  r.service.report(0.0);
  r.service.on_trial(wire::from_wire(trial(2, msg::TRIAL_ABORT, 2)), 0.0);
  EXPECT_EQ(r.port.status().state(), msg::PLANT_SAFE);
  EXPECT_EQ(r.port.status().safe_reason(), msg::SAFE_ABORTED);
  EXPECT_EQ(r.port.status().request_id(), 2u);
  EXPECT_EQ(r.port.status().safe_events(), 1u);
  r.service.poll(0.0);
  ASSERT_EQ(r.port.record.faults.size(), 1u);
  EXPECT_EQ(r.port.record.faults[0], "iteration 2: aborted by the controller");
  EXPECT_NE(log.text().find("warning: iteration 2: safe output: aborted by the controller\n"), std::string::npos)
      << log.text();
  // An abort when nothing runs only answers with the status.
  r.service.on_trial(wire::from_wire(trial(3, msg::TRIAL_ABORT, 2)), 0.0);
  EXPECT_EQ(r.port.status().request_id(), 3u);
  EXPECT_EQ(r.port.status().safe_events(), 1u);
}

TEST(PlantService, FinishSaysSoAndTheStatusIsFinished) {
  SimRig r(ten_samples());
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_FINISH)), 0.0);
  EXPECT_EQ(r.port.status().state(), msg::PLANT_FINISHED);
  ASSERT_EQ(r.port.record.events.size(), 1u);
  EXPECT_EQ(r.port.record.events[0], "the experiment is finished");
  const std::size_t statuses = r.port.statuses.size();
  r.service.poll(0.01);  // Idle -> Finished: reported once more, no fault
  EXPECT_EQ(r.port.statuses.size(), statuses + 1);
  EXPECT_TRUE(r.port.record.faults.empty());
}

TEST(PlantService, WatchdogGoesSafeAndTheStatusGivesTheReason) {
  SimRig r(ten_samples());
  ASSERT_TRUE(r.service.open(10.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 10.0);
  r.service.on_command(wire::from_wire(command(1, 1, 0)), 10.0);
  r.service.poll(10.45);  // 0.45 s after the command: the deadline is 0.5 s
  EXPECT_EQ(r.port.status().state(), msg::PLANT_RUNNING);
  EXPECT_TRUE(r.port.record.faults.empty());
  r.service.poll(10.55);
  EXPECT_EQ(r.port.status().state(), msg::PLANT_SAFE);
  EXPECT_EQ(r.port.status().safe_reason(), msg::SAFE_WATCHDOG);
  EXPECT_EQ(r.port.status().safe_events(), 1u);
  ASSERT_EQ(r.port.record.faults.size(), 1u);
  EXPECT_EQ(r.port.record.faults[0].rfind("iteration 1: no valid command for 0.55", 0), 0u) << r.port.record.faults[0];
  // Safe: no state is sent again and nothing trips twice.
  const std::size_t states = r.port.states.size();
  r.service.poll(11.0);
  EXPECT_EQ(r.port.states.size(), states);
  EXPECT_EQ(r.port.record.faults.size(), 1u);
}

TEST(PlantService, TheOperatorClearsALatchedRigFaultOncePerRequest) {
  FakeRig r(ten_samples());
  r.backend.fault_after = 2;
  LogCapture log;
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 0.0);
  r.service.on_command(wire::from_wire(command(1, 1, 0)), 0.0);
  r.service.on_command(wire::from_wire(command(1, 1, 1)), 0.0);  // the rig faults in this period
  r.service.report(0.0);
  EXPECT_EQ(r.port.status().state(), msg::PLANT_SAFE);
  EXPECT_EQ(r.port.status().safe_reason(), msg::SAFE_RIG_FAULT);
  ASSERT_EQ(r.port.record.faults.size(), 1u);
  EXPECT_EQ(r.port.record.faults[0], "iteration 1: sample 2: sensor stuck");
  // Latched: a new start is refused until the operator has looked.
  r.service.on_trial(wire::from_wire(trial(2, msg::TRIAL_START)), 0.1);
  EXPECT_EQ(r.port.status().state(), msg::PLANT_SAFE);
  EXPECT_EQ(r.port.status().safe_reason(), msg::SAFE_RIG_FAULT);
  r.service.on_operator(wire::from_wire(clear_fault(9)), 0.2);
  EXPECT_EQ(r.backend.clears, 1);
  EXPECT_EQ(r.port.status().state(), msg::PLANT_IDLE);
  EXPECT_EQ(r.port.status().safe_reason(), msg::SAFE_NONE);
  ASSERT_EQ(r.port.record.events.size(), 1u);
  EXPECT_EQ(r.port.record.events[0], "the operator cleared the latched rig fault");
  EXPECT_NE(log.text().find("warning: the operator cleared the latched rig fault\n"), std::string::npos) << log.text();
  const std::size_t statuses = r.port.statuses.size();
  r.service.on_operator(wire::from_wire(clear_fault(9)), 0.3);  // the same request again: acted on once
  EXPECT_EQ(r.port.statuses.size(), statuses);
  msg::OperatorCommand other = clear_fault(10);
  other.action(99);  // an action this release does not know
  r.service.on_operator(wire::from_wire(other), 0.3);
  EXPECT_EQ(r.port.statuses.size(), statuses);
  r.service.on_operator(wire::from_wire(clear_fault(11)), 0.4);  // nothing latched now
  ASSERT_EQ(r.port.record.events.size(), 2u);
  EXPECT_EQ(r.port.record.events[1], "clear-fault: no latched fault");
  EXPECT_EQ(r.backend.clears, 1);
  r.service.on_trial(wire::from_wire(trial(3, msg::TRIAL_START)), 0.5);
  EXPECT_EQ(r.port.status().state(), msg::PLANT_RUNNING);
}

TEST(PlantService, ALostLockstepStateIsSentAgainAfterATenthOfASecond) {
  SimRig r(ten_samples());
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 0.0);
  ASSERT_EQ(r.port.states.size(), 1u);
  r.service.poll(0.09);
  EXPECT_EQ(r.port.states.size(), 1u);
  r.service.poll(0.11);
  ASSERT_EQ(r.port.states.size(), 2u);
  EXPECT_EQ(r.port.states[1].sample(), 0u);  // the same state again
  EXPECT_EQ(r.port.states[1].x1(), r.port.states[0].x1());
  r.service.poll(0.20);  // 0.09 s after the resend
  EXPECT_EQ(r.port.states.size(), 2u);
  r.service.on_command(wire::from_wire(command(1, 1, 0)), 0.25);
  ASSERT_EQ(r.port.states.size(), 3u);
  EXPECT_EQ(r.port.states[2].sample(), 1u);
  r.service.poll(0.34);  // 0.09 s after the answer
  EXPECT_EQ(r.port.states.size(), 3u);
  r.service.poll(0.36);
  ASSERT_EQ(r.port.states.size(), 4u);
  EXPECT_EQ(r.port.states[3].sample(), 1u);
  EXPECT_EQ(r.service.core().counters().safe_events, 0u);  // 0.11 s apart: the watchdog is quiet
  // Both answers to the state sent twice arrive: the second is a duplicate, and the stop says why.
  r.service.on_command(wire::from_wire(command(1, 1, 1)), 0.37);
  r.service.on_command(wire::from_wire(command(1, 1, 1)), 0.37);
  LogCapture log;
  r.service.stop();
  EXPECT_NE(log.text().find("info: lockstep: 2 states sent again (no command within 0.1 s); dropped 0 stale, 1 "
                            "duplicate, 0 session, 0 idle, 0 not finite, 0 future\n"
                            "info: stopped: 0 late of 0 ticks, 1 dropped commands, 0 safe events\n"),
            std::string::npos)
      << log.text();
}

TEST(PlantService, TheStatusGoesOutOnceASecondAndHealthTicksOnEveryPoll) {
  SimRig r(ten_samples());
  ASSERT_TRUE(r.service.open(5.0));
  ASSERT_EQ(r.port.statuses.size(), 1u);
  r.service.poll(5.5);
  r.service.poll(6.0);  // exactly a second: not yet
  EXPECT_EQ(r.port.statuses.size(), 1u);
  r.service.poll(6.01);
  EXPECT_EQ(r.port.statuses.size(), 2u);
  r.service.poll(6.9);
  EXPECT_EQ(r.port.statuses.size(), 2u);
  r.service.poll(7.02);
  EXPECT_EQ(r.port.statuses.size(), 3u);
  EXPECT_EQ(r.port.status().state(), msg::PLANT_IDLE);
  EXPECT_EQ(r.port.record.ticks, 5);
}

TEST(PlantService, IdlesTheBackendOnlyWhileNoIterationRuns) {
  FakeRig r(ten_samples());
  ASSERT_TRUE(r.service.open(0.0));
  r.service.poll(0.01);
  EXPECT_EQ(r.backend.idles, 1);
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 0.02);
  r.service.poll(0.03);
  EXPECT_EQ(r.backend.idles, 1);
}

TEST(PlantService, LockstepWaitsFiftyMillisecondsAtMost) {
  SimRig r(ten_samples());
  ASSERT_TRUE(r.service.open(0.0));
  EXPECT_TRUE(r.service.lockstep());
  EXPECT_EQ(r.service.next_wait(0.0), 0.05);
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 0.0);
  EXPECT_EQ(r.service.next_wait(0.0), 0.05);  // lockstep: the commands pace it, not the clock
}

TEST(PlantService, RealtimeTicksWhenDueAndCountsTheLateOnes) {
  SimRig r(ten_samples({"plant.clock=realtime"}));
  ASSERT_TRUE(r.service.open(0.0));
  EXPECT_FALSE(r.service.lockstep());
  EXPECT_EQ(r.service.next_wait(0.0), 0.05);                               // not ticking yet
  const auto at = [](double periods) { return 1.0 + periods * kPeriod; };  // time since the start
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), at(0));
  ASSERT_EQ(r.port.states.size(), 1u);  // sample 0
  EXPECT_NEAR(r.service.next_wait(at(0.4)), 0.6 * kPeriod, 1e-12);
  r.service.on_command(wire::from_wire(command(1, 1, 0, 3.0, 2.0)), at(0.5));  // held, not applied
  EXPECT_EQ(r.port.states.size(), 1u);
  r.service.poll(at(0.5));  // not due
  EXPECT_EQ(r.service.core().counters().ticks, 0u);
  EXPECT_EQ(r.service.core().sample(), 0u);
  r.service.poll(at(1.01));  // due: the command for sample 0 came in time
  EXPECT_EQ(r.service.core().counters().ticks, 1u);
  EXPECT_EQ(r.service.core().counters().late, 0u);
  ASSERT_EQ(r.port.states.size(), 2u);
  EXPECT_EQ(r.port.states[1].sample(), 1u);
  EXPECT_NEAR(r.service.next_wait(at(1.01)), 0.99 * kPeriod, 1e-12);
  r.service.poll(at(2.01));  // nothing for sample 1: late, the held command again
  r.service.poll(at(3.01));  // nor for sample 2
  EXPECT_EQ(r.service.core().counters().ticks, 3u);
  EXPECT_EQ(r.service.core().counters().late, 2u);
  EXPECT_EQ(r.port.states.back().sample(), 3u);
  EXPECT_EQ(r.service.core().mode(), PlantMode::Running);
  EXPECT_EQ(r.service.next_wait(at(10)), 0.0);  // overdue: no wait
}

TEST(PlantService, RealtimeAfterAStallSkipsTheMissedPeriodsAndDoesNotBurst) {
  SimRig r(ten_samples({"plant.clock=realtime", "plant.watchdog=1", "trial.duration=0.1"}));
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 0.0);  // the first tick due at 1 T
  r.service.poll(100.3 * kPeriod);                                       // woke 99.3 periods late
  // One tick ran (sample 1); the periods 2 T .. 100 T were skipped, each a late tick and a sample of
  // its own (the index stays the time): 100 periods went by, 100 ticks counted, all late (no
  // command came at all), and one state went out after them (sample 0's at the start, then 100's).
  EXPECT_EQ(r.service.core().sample(), 100u);
  EXPECT_EQ(r.service.core().counters().ticks, 100u);
  EXPECT_EQ(r.service.core().counters().late, 100u);
  EXPECT_EQ(r.port.states.size(), 2u);
  EXPECT_EQ(r.port.states.back().sample(), 100u);
  EXPECT_EQ(r.service.core().mode(), PlantMode::Running);  // the watchdog counts ticks run, not skipped
  r.service.poll(100.8 * kPeriod);                         // the next tick keeps the grid: 101 T, not at once
  EXPECT_EQ(r.service.core().sample(), 100u);
  r.service.poll(101.05 * kPeriod);
  EXPECT_EQ(r.service.core().sample(), 101u);
  EXPECT_EQ(r.service.core().counters().ticks, 101u);
}

TEST(PlantService, RealtimeHomesThenRunsAndLogsIt) {
  FakeRig r(ten_samples({"plant.clock=realtime", "plant.watchdog=1"}));
  r.backend.homing_ticks = 3;
  LogCapture log;
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 0.0);  // the start is the first homing tick
  EXPECT_EQ(r.port.status().state(), msg::PLANT_HOMING);
  EXPECT_TRUE(r.port.states.empty());
  double t = 0.0;
  for (int i = 0; i < 3; ++i) r.service.poll(t += kPeriod);
  EXPECT_EQ(r.service.core().mode(), PlantMode::Running);
  ASSERT_EQ(r.port.states.size(), 1u);  // sample 0 as soon as the joint is home
  EXPECT_EQ(r.port.states[0].sample(), 0u);
  EXPECT_EQ(r.port.status().state(), msg::PLANT_RUNNING);
  EXPECT_EQ(r.service.core().counters().ticks, 0u);  // homing periods are not ticks
  EXPECT_NE(log.text().find("info: iteration 1: homed in 0.00 s, start state x1 = 0.1000 rad, x2 = 0.0000 rad/s\n"),
            std::string::npos)
      << log.text();
}

TEST(PlantService, StopAppliesTheSafeOutputAndLogsTheFinalLine) {
  FakeRig r(ten_samples({"plant.clock=realtime", "plant.watchdog=1"}));
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 0.0);
  r.service.on_command(wire::from_wire(command(1, 1, 5)), 0.0);  // from the future: dropped
  r.service.poll(kPeriod);
  r.service.poll(2 * kPeriod);
  const int safe_before = r.backend.safe_outputs;
  LogCapture log;
  r.service.stop();
  EXPECT_EQ(r.backend.safe_outputs, safe_before + 1);
  // The safe output said first, the timing line (plant_realtime_test.cpp checks it), then the final
  // line in its form.
  const std::string final_line = "info: stopped: 2 late of 2 ticks, 1 dropped commands, 0 safe events\n";
  ASSERT_GE(log.text().size(), final_line.size());
  EXPECT_EQ(log.text().substr(log.text().size() - final_line.size()), final_line) << log.text();
  const std::string safe_line = "info: safe output written: both valves at the preload u_o = 2.5 V\n";
  EXPECT_EQ(log.text().rfind(safe_line + "info: timing: ", 0), 0u) << log.text();
}

}  // namespace
}  // namespace pam::services
