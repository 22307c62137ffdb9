// pam-plant's realtime loop apart from DDS (plant_service.hpp's tick_due, next_tick, the timing)
// and the real-time helpers it uses: the latency histogram (cases worked out by hand), the CPU
// lists of plant.realtime_cpus, and a watchdog that does not blame the controller for the plant's
// own stall.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "plant_service_fixtures.hpp"
#include "services/common/realtime.hpp"
#include "util/cpu_list.hpp"
#include "util/latency_histogram.hpp"

namespace pam::services {
namespace {

using namespace plant_test;  // NOLINT: the fixtures of the plant tests

TEST(LatencyHistogram, QuantilesOfTenValuesAreTheUpperEdgesOfTheirMicrosecondBins) {
  util::LatencyHistogram h(0.0, 0.01);
  EXPECT_TRUE(std::isnan(h.quantile(0.5)));
  for (int i = 1; i <= 10; ++i) h.record(i * 100e-6 + 0.3e-6);  // 100.3, 200.3, ..., 1000.3 us
  EXPECT_EQ(h.count(), 10u);
  // Rank ceil(0.5 * 10) = 5: 500.3 us, in bin [500, 501) -> 501 us.
  EXPECT_NEAR(h.quantile(0.5), 501e-6, 1e-12);
  // Rank ceil(0.99 * 10) = 10 = the count: the exact maximum.
  EXPECT_DOUBLE_EQ(h.quantile(0.99), 1000.3e-6);
  EXPECT_DOUBLE_EQ(h.quantile(1.0), 1000.3e-6);
  EXPECT_DOUBLE_EQ(h.min(), 100.3e-6);
  EXPECT_NEAR(h.quantile(0.1), 101e-6, 1e-12);  // rank 1
}

TEST(LatencyHistogram, OutsideTheRangeTheExactMinimumAndMaximumAnswer) {
  util::LatencyHistogram h(-0.001, 0.002);  // -1 ms .. 2 ms
  h.record(-0.005);                         // under
  h.record(-0.0005);                        // -500 us
  h.record(0.0001);                         // 100 us
  h.record(0.5);                            // over
  h.record(std::nan(""));                   // not counted
  EXPECT_EQ(h.count(), 4u);
  EXPECT_DOUBLE_EQ(h.quantile(0.25), -0.005);    // rank 1: under -> the minimum
  EXPECT_NEAR(h.quantile(0.5), -499e-6, 1e-12);  // rank 2: bin [-500, -499)
  EXPECT_NEAR(h.quantile(0.75), 101e-6, 1e-12);  // rank 3
  EXPECT_DOUBLE_EQ(h.quantile(1.0), 0.5);
}

TEST(CpuList, ListsRangesLastAndClearErrors) {
  EXPECT_TRUE(util::parse_cpu_list("", 2).empty());
  EXPECT_EQ(util::parse_cpu_list("last", 2), (std::vector<int>{1}));
  EXPECT_EQ(util::parse_cpu_list("1", 2), (std::vector<int>{1}));
  EXPECT_EQ(util::parse_cpu_list("3,0-2,1", 8), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(util::parse_cpu_list("7", 2), (std::vector<int>{7}));  // kept: the service says it is not there
  for (const char* bad : {"a", "1,", "2-1", "1;2", "-1", "1 2", "99999"}) {
    EXPECT_THROW(util::parse_cpu_list(bad, 2), std::invalid_argument) << bad;
  }
  try {
    util::parse_cpu_list("2-1", 4);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("backwards"), std::string::npos) << e.what();
  }
}

TEST(RealtimeConfig, ABadCpuListIsAConfigErrorNamingTheKey) {
  try {
    ten_samples({"plant.clock=realtime", "plant.realtime_cpus=1;2"});
    FAIL() << "accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("plant.realtime_cpus"), std::string::npos) << e.what();
  }
  const config::Experiment ok = ten_samples({"plant.clock=realtime", "plant.realtime_cpus=last"});
  EXPECT_EQ(ok.plant_service.realtime_cpus, "last");
  EXPECT_TRUE(ok.plant_service.lock_memory);  // the default
}

TEST(RealtimeConfig, TheControllerRunsAsThePlantUnlessItsOwnKeysSayOtherwise) {
  const config::Experiment same =
      ten_samples({"plant.clock=realtime", "plant.realtime_cpus=1", "plant.realtime_priority=70"});
  EXPECT_EQ(same.controller_service.cpus(same.plant_service), "1");
  EXPECT_EQ(same.controller_service.priority(same.plant_service), 70);
  EXPECT_EQ(loop_cpus(same, 2), (std::vector<int>{1}));
  const config::Experiment split =
      ten_samples({"plant.clock=realtime", "plant.realtime_cpus=last", "plant.realtime_priority=70",
                   "controller.realtime_cpus=0", "controller.realtime_priority=60"});
  EXPECT_EQ(split.controller_service.cpus(split.plant_service), "0");
  EXPECT_EQ(split.controller_service.priority(split.plant_service), 60);
  EXPECT_EQ(loop_cpus(split, 4), (std::vector<int>{0, 3}));  // memory and monitor get 1 and 2
  const config::Experiment floating =
      ten_samples({"plant.clock=realtime", "plant.realtime_cpus=1", "controller.realtime_cpus="});
  EXPECT_EQ(floating.controller_service.cpus(floating.plant_service), "");
  try {
    ten_samples({"plant.clock=realtime", "controller.realtime_cpus=first"});
    FAIL() << "accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("controller.realtime_cpus"), std::string::npos) << e.what();
  }
  try {
    ten_samples({"controller.realtime_priority=-2"});
    FAIL() << "accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("controller.realtime_priority"), std::string::npos) << e.what();
  }
}

TEST(RealtimeHost, ADamonMonitorThatIsOnIsNamedWithItsSamplingInterval) {
  const auto root = std::filesystem::temp_directory_path() / ("pam-damon-" + std::to_string(::getpid()));
  std::filesystem::remove_all(root);
  EXPECT_EQ(damon_warning(root.string()), "");  // no DAMON at all
  const auto k0 = root / "kernel/mm/damon/admin/kdamonds/0";
  std::filesystem::create_directories(k0 / "contexts/0/monitoring_attrs/intervals");
  std::ofstream(k0 / "state") << "off\n";
  std::ofstream(k0 / "contexts/0/monitoring_attrs/intervals/sample_us") << "500000\n";
  EXPECT_EQ(damon_warning(root.string()), "");  // there, but off
  std::ofstream(k0 / "state") << "on\n";
  const std::string w = damon_warning(root.string());
  EXPECT_NE(w.find("DAMON memory monitor is on (kdamond 0 (sampling every 500 ms))"), std::string::npos) << w;
  EXPECT_NE(w.find("echo off > " + (root / "kernel/mm/damon/admin/kdamonds/N/state").string()), std::string::npos) << w;
  std::filesystem::remove_all(root);
}

const auto at = [](double periods) { return 1.0 + periods * kPeriod; };

TEST(PlantRealtime, NextTickIsTheAbsoluteTimeOfTheNextPeriodWhileTicking) {
  SimRig r(ten_samples({"plant.clock=realtime"}));
  ASSERT_TRUE(r.service.open(0.0));
  EXPECT_LT(r.service.next_tick(), 0.0);  // idle: not ticking
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), at(0));
  EXPECT_DOUBLE_EQ(r.service.next_tick(), at(1));
  r.service.tick_due(at(0.5));  // not due: nothing
  EXPECT_EQ(r.service.core().counters().ticks, 0u);
  r.service.tick_due(at(1.02));
  EXPECT_EQ(r.service.core().counters().ticks, 1u);
  EXPECT_DOUBLE_EQ(r.service.next_tick(), at(2));  // absolute: the late wake-up does not shift it
  {
    ASSERT_EQ(r.service.wakeup().count(), 1u);
    EXPECT_NEAR(r.service.wakeup().max(), 0.02 * kPeriod, 1e-12);
  }
}

TEST(PlantRealtime, ResponseAndLatenessOfEachCommandAreTimedOnceFromItsState) {
  SimRig r(ten_samples({"plant.clock=realtime"}));
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), at(0));  // state 0 out at at(0), due at(1)
  r.service.on_command(wire::from_wire(command(1, 1, 0)), at(0.3));        // response 0.3 T, lateness -0.7 T
  r.service.on_command(wire::from_wire(command(1, 1, 0)), at(0.4));        // a repeat: not timed again
  r.service.tick_due(at(1.0));                                             // state 1 out at at(1), due at(2)
  r.service.tick_due(at(2.0));                                             // nothing for sample 1: late
  r.service.on_command(wire::from_wire(command(1, 1, 1)), at(2.5));  // sample 1's, after its tick: lateness +0.5 T
  r.service.on_command(wire::from_wire(command(9, 1, 2)), at(2.6));  // another session: dropped, not timed
  EXPECT_EQ(r.service.core().counters().late, 1u);
  const auto& resp = r.service.response();
  const auto& late = r.service.lateness();
  ASSERT_EQ(resp.count(), 2u);
  ASSERT_EQ(late.count(), 2u);
  EXPECT_NEAR(resp.min(), 0.3 * kPeriod, 1e-9);
  EXPECT_NEAR(resp.max(), 1.5 * kPeriod, 1e-9);
  EXPECT_NEAR(late.min(), -0.7 * kPeriod, 1e-9);
  EXPECT_NEAR(late.max(), 0.5 * kPeriod, 1e-9);
}

TEST(PlantRealtime, APlantStalledWithItsHostDoesNotTripTheWatchdog) {
  // Deadline 5 periods (the realtime default). The controller answers at once; then the plant's own
  // thread sleeps 20 periods (a VM's pause): the next tick finds an answered state and goes on.
  SimRig r(ten_samples({"plant.clock=realtime", "trial.duration=0.01"}));  // 100 samples
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), at(0));
  r.service.on_command(wire::from_wire(command(1, 1, 0)), at(0.1));
  r.service.tick_due(at(20));
  EXPECT_EQ(r.service.core().mode(), PlantMode::Running);
  EXPECT_EQ(r.service.core().counters().safe_events, 0u);
  // The tick due at 1 ran; those due at 2..20 were slept through: each a sample of its own (the
  // index stays the time), counted late, and only the state after them went out.
  EXPECT_EQ(r.service.core().sample(), 20u);
  EXPECT_EQ(r.service.core().counters().ticks, 20u);
  EXPECT_EQ(r.service.core().counters().late, 19u);
  ASSERT_FALSE(r.port.states.empty());
  EXPECT_EQ(r.port.states.back().sample(), 20u);
  EXPECT_DOUBLE_EQ(r.port.states.back().t(), 20 * kPeriod);
  EXPECT_EQ(r.port.states.size(), 2u);  // sample 0's, then sample 20's
}

TEST(PlantRealtime, ASkippedPeriodIsIntegratedWithTheHeldCommandLikeATick) {
  // The simulated rig goes through a period the plant slept through as it would have with the
  // tick: the same state as two ticks in time, with the same held command.
  SimRig slept(ten_samples({"plant.clock=realtime", "plant.watchdog=1"}));
  SimRig awake(ten_samples({"plant.clock=realtime", "plant.watchdog=1"}));
  for (SimRig* r : {&slept, &awake}) {
    ASSERT_TRUE(r->service.open(0.0));
    r->service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), at(0));
    r->service.on_command(wire::from_wire(command(1, 1, 0, 4.0, 1.0)), at(0.1));
  }
  slept.service.tick_due(at(2.5));  // ticks 1 (run) and 2 (slept through)
  awake.service.tick_due(at(1));
  awake.service.tick_due(at(2));
  EXPECT_EQ(slept.service.core().sample(), awake.service.core().sample());
  EXPECT_EQ(slept.service.core().state().x1, awake.service.core().state().x1);
  EXPECT_EQ(slept.service.core().state().x2, awake.service.core().state().x2);
}

TEST(PlantRealtime, TheLastPeriodsSleptThroughEndTheIteration) {
  SimRig r(ten_samples({"plant.clock=realtime", "plant.watchdog=1"}));
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), at(0));
  r.service.on_command(wire::from_wire(command(1, 1, 0)), at(0.1));
  r.service.tick_due(at(30));  // far past the iteration's 10 samples
  EXPECT_EQ(r.service.core().mode(), PlantMode::Done);
  EXPECT_EQ(r.service.core().sample(), 10u);
}

TEST(PlantRealtime, AControllerSilentForTheDeadlineInTicksTripsIt) {
  SimRig r(ten_samples({"plant.clock=realtime", "trial.duration=0.01"}));  // 100 samples
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), at(0));
  r.service.on_command(wire::from_wire(command(1, 1, 0)), at(0.1));
  // State 1 goes out at the first tick and is never answered: the deadline counts from there, so
  // the sixth tick (5 periods later, 6 ticks since the last command) trips.
  for (int k = 1; k <= 6; ++k) {
    EXPECT_EQ(r.service.core().mode(), PlantMode::Running) << "tick " << k;
    r.service.tick_due(at(k + 0.01));  // states go out, no command comes back
  }
  EXPECT_EQ(r.service.core().mode(), PlantMode::Safe);
  EXPECT_EQ(r.service.core().safe_reason(), SafeReason::Watchdog);
  EXPECT_EQ(r.service.core().counters().safe_events, 1u);
}

TEST(PlantRealtime, EachDroppedCommandIsCountedUnderItsReason) {
  SimRig r(ten_samples({"plant.clock=realtime"}));
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_command(wire::from_wire(command(1, 1, 0)), at(0));  // before any start: idle
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), at(0));
  r.service.on_command(wire::from_wire(command(1, 1, 0)), at(0.2));  // taken
  r.service.tick_due(at(1));
  r.service.tick_due(at(2));
  r.service.tick_due(at(3));                                                            // at sample 3
  r.service.on_command(wire::from_wire(command(1, 1, 1)), at(3.1));                     // two behind: stale
  r.service.on_command(wire::from_wire(command(1, 1, 2)), at(3.2));                     // one behind: held, not dropped
  r.service.on_command(wire::from_wire(command(1, 1, 7)), at(3.3));                     // ahead: future
  r.service.on_command(wire::from_wire(command(8, 1, 3)), at(3.4));                     // another start: session
  r.service.on_command(wire::from_wire(command(1, 2, 3)), at(3.5));                     // another iteration: session
  r.service.on_command(wire::from_wire(command(1, 1, 3, std::nan(""), 2.5)), at(3.6));  // not finite
  const PlantCounters& n = r.service.core().counters();
  EXPECT_EQ(n.dropped_idle, 1u);
  EXPECT_EQ(n.dropped_stale, 1u);
  EXPECT_EQ(n.dropped_future, 1u);
  EXPECT_EQ(n.dropped_session, 2u);
  EXPECT_EQ(n.dropped_not_finite, 1u);
  EXPECT_EQ(n.dropped_duplicate, 0u);  // a realtime repeat of the held sample is not a drop
  EXPECT_EQ(n.dropped, 6u);            // the sum, as the final line says
  LogCapture log;
  r.service.stop();
  EXPECT_NE(log.text().find("dropped 1 stale, 0 duplicate, 2 session, 1 idle, 1 not finite, 1 future\n"),
            std::string::npos)
      << log.text();
  EXPECT_NE(log.text().find("6 dropped commands"), std::string::npos) << log.text();
}

TEST(PlantRealtime, ACommandAfterTheStopIsDroppedNotWrittenAfterTheSafeOutput) {
  // SIGTERM: the safe output goes out; a command still on its way (the controller has not heard of
  // the stop) must not reach the valves after it (GatewayRig.gateway_sigterm saw one once).
  FakeRig r(ten_samples({"plant.clock=realtime", "plant.watchdog=1"}));
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), at(0));
  r.service.on_command(wire::from_wire(command(1, 1, 0)), at(0.2));
  const int safe_before = r.backend.safe_outputs;
  r.service.stop();
  EXPECT_EQ(r.backend.safe_outputs, safe_before + 1);
  r.service.on_command(wire::from_wire(command(1, 1, 0)), at(0.3));
  EXPECT_EQ(r.service.core().counters().dropped_idle, 1u);
  r.service.tick_due(at(1));  // and no tick moves anything either
  EXPECT_EQ(r.backend.periods, 0u);
}

TEST(PlantRealtime, StopLogsTheTimingLineBeforeTheFinalLine) {
  FakeRig r(ten_samples({"plant.clock=realtime", "plant.watchdog=1"}));
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), at(0));
  r.service.on_command(wire::from_wire(command(1, 1, 0)), at(0.25));  // response 25 us at 0.1 ms; lateness -75 us
  r.service.tick_due(at(1));
  LogCapture log;
  r.service.stop();
  EXPECT_EQ(log.text(),
            "info: safe output written: both valves at the preload u_o = 2.5 V\n"
            "info: timing: command response median 25 us, p99 25 us, p99.9 25 us, max 25 us (1 commands); "
            "lateness median -75 us, p99 -75 us, p99.9 -75 us, max -75 us (period 100 us); "
            "tick wake-up median 0 us, p99 0 us, p99.9 0 us, max 0 us (1 ticks); "
            "dropped 0 stale, 0 duplicate, 0 session, 0 idle, 0 not finite, 0 future\n"
            "info: stopped: 0 late of 1 ticks, 0 dropped commands, 0 safe events\n");
}

}  // namespace
}  // namespace pam::services
