// pam-plant's core over the gateway backend, against the emulated rig in-process on a test clock:
// homing before Running, the setpoints out as soon as the command arrives (not at the next tick),
// a sensor fault -> safe output, latched across starts until clear_fault().
#include <gtest/gtest.h>

#include <memory>

#include "config/experiment_config.hpp"
#include "rig/emulator.hpp"
#include "rig/register_codec.hpp"
#include "services/plant/gateway_backend.hpp"
#include "services/plant/plant_core.hpp"
#include "support/emulator_driver.hpp"

namespace pam::services {
namespace {

struct GatewayRig {
  config::Experiment e = config::load_experiment(
      "", {"plant.backend=gateway", "plant.clock=realtime", "trial.period=0.005", "trial.duration=0.5",
           "gateway.module_watchdog_register=4096", "gateway.module_watchdog_unit=0.1", "gateway.safe_l_register=4098",
           "gateway.safe_r_register=4099"});
  double clock = 0.0;
  rig::EmulatorCore core{rig::emulator_setup(e), {}};
  GatewayBackend backend{e, std::make_unique<test::EmulatorDriver>(core, e.gateway, clock), [this] { return clock; }};
  PlantCore plant{backend, e};
  GatewayRig() { backend.open(clock); }
  void tick() {
    clock += e.trial.period;
    plant.tick(clock);
  }
  void home() {
    for (int i = 0; i < 4000 && plant.mode() == PlantMode::Homing; ++i) tick();
  }
};

TEST(GatewayPlant, HomesThenRunsWithSetpointsOutOnArrival) {
  GatewayRig r;
  r.plant.start(1, 1, r.clock, 7);
  EXPECT_EQ(r.plant.mode(), PlantMode::Homing);
  r.home();
  ASSERT_EQ(r.plant.mode(), PlantMode::Running);
  EXPECT_NEAR(r.plant.state().x1, r.e.plant.initial_state.x1, r.e.gateway.homing_tolerance + 0.005);
  EXPECT_EQ(r.plant.sample(), 0u);
  const auto writes = r.core.record().size();
  ASSERT_TRUE(r.plant.offer({1, 0, 4.0, 1.0, 7}, r.clock));
  ASSERT_EQ(r.core.record().size(), writes + 2);  // both valves written at once, before any tick
  EXPECT_NEAR(r.core.u_l(), 4.0, 1e-3);
  EXPECT_NEAR(r.core.u_r(), 1.0, 1e-3);
  r.tick();
  EXPECT_EQ(r.plant.sample(), 1u);
  EXPECT_EQ(r.core.record().size(), writes + 2);  // the tick only read the sensor
  EXPECT_EQ(r.plant.counters().late, 0u);
  // No command for sample 1 before the tick: the held one goes out again, counted late.
  r.tick();
  EXPECT_EQ(r.plant.counters().late, 1u);
  EXPECT_EQ(r.core.record().size(), writes + 4);
}

TEST(GatewayPlant, APeriodSleptThroughAdvancesTheSampleWithoutAnExchange) {
  // Real I/O: the rig moved on by itself during a stall; the skipped periods are indices of their
  // own but write and read nothing (no burst of exchanges after a stall).
  GatewayRig r;
  r.plant.start(1, 1, r.clock, 7);
  r.home();
  ASSERT_EQ(r.plant.mode(), PlantMode::Running);
  ASSERT_TRUE(r.plant.offer({1, 0, 4.0, 1.0, 7}, r.clock));
  const auto writes = r.core.record().size();
  r.plant.missed_period();
  r.plant.missed_period();
  EXPECT_EQ(r.plant.sample(), 2u);
  EXPECT_EQ(r.core.record().size(), writes);
  EXPECT_EQ(r.plant.counters().late, 2u);
  r.tick();  // the next tick measures the rig where it now is
  EXPECT_EQ(r.plant.sample(), 3u);
}

TEST(GatewayPlant, SensorFaultGoesSafeAndStaysLatchedUntilCleared) {
  GatewayRig r;
  r.plant.start(1, 1, r.clock, 7);
  r.home();
  ASSERT_EQ(r.plant.mode(), PlantMode::Running);
  r.plant.offer({1, 0, 3.0, 2.0, 7}, r.clock);
  r.core.set_fault(rig::EmuFault::Nan, 0, r.clock);
  r.tick();
  EXPECT_EQ(r.plant.mode(), PlantMode::Safe);
  EXPECT_EQ(r.plant.safe_reason(), SafeReason::RigFault);
  EXPECT_NE(r.plant.reason().find("not finite"), std::string::npos) << r.plant.reason();
  EXPECT_NEAR(r.core.u_l(), rig::safe_volts(r.e.gateway, r.e.plant.pam.u_o), 1e-3);
  EXPECT_NEAR(r.core.u_r(), rig::safe_volts(r.e.gateway, r.e.plant.pam.u_o), 1e-3);
  r.core.set_fault(rig::EmuFault::None, 0, r.clock);
  r.plant.start(1, 1, r.clock, 8);  // the controller asks again: refused while latched
  EXPECT_EQ(r.plant.mode(), PlantMode::Safe);
  EXPECT_NE(r.plant.reason().find("pamctl clear-fault"), std::string::npos) << r.plant.reason();
  EXPECT_TRUE(r.plant.clear_fault(r.clock));
  EXPECT_FALSE(r.plant.clear_fault(r.clock));  // nothing left to clear
  EXPECT_EQ(r.plant.mode(), PlantMode::Idle);
  r.plant.start(1, 1, r.clock, 9);
  EXPECT_EQ(r.plant.mode(), PlantMode::Homing);
  r.home();
  EXPECT_EQ(r.plant.mode(), PlantMode::Running);
}

TEST(GatewayPlant, WatchdogStillAppliesWhileRunning) {
  GatewayRig r;
  r.plant.start(1, 1, r.clock, 7);
  r.home();
  ASSERT_EQ(r.plant.mode(), PlantMode::Running);
  r.plant.offer({1, 0, 6.0, 0.0, 7}, r.clock);
  for (int i = 0; i < 10; ++i) {
    r.tick();
    r.plant.watchdog(r.clock);
  }
  EXPECT_EQ(r.plant.mode(), PlantMode::Safe);
  EXPECT_EQ(r.plant.safe_reason(), SafeReason::Watchdog);
  EXPECT_FALSE(r.plant.latched());  // a missing controller is not a rig fault: the next start runs
  EXPECT_NEAR(r.core.u_l(), rig::safe_volts(r.e.gateway, r.e.plant.pam.u_o), 1e-3);
}

TEST(GatewayPlant, WatchdogCountsFromTheStateThatWentOutNotFromAStallOfThePlantItself) {
  GatewayRig r;
  r.plant.start(1, 1, r.clock, 7);
  r.home();
  ASSERT_EQ(r.plant.mode(), PlantMode::Running);
  r.plant.published(r.clock);
  r.plant.offer({1, 0, 3.0, 2.0, 7}, r.clock);
  // The plant's own tick blocks 40 ms in I/O (the deadline is 25 ms), then publishes the state.
  r.clock += 0.040;
  r.plant.tick(r.clock);
  r.plant.published(r.clock);
  EXPECT_FALSE(r.plant.watchdog(r.clock + 0.001));  // the controller has had 1 ms, not 41
  // The plant ticks on, unanswered: 4 more periods (20 ms since the state) are within the deadline.
  for (int i = 0; i < 4; ++i) r.tick();
  EXPECT_FALSE(r.plant.watchdog(r.clock + 0.004));
  r.tick();
  EXPECT_TRUE(r.plant.watchdog(r.clock + 0.001));  // now it has had the deadline (26 ms, 6 ticks)
}

TEST(GatewayPlant, WatchdogNeedsTheDeadlineInTicksToo) {
  // The time since the last command alone is not enough: the plant must have run the deadline's
  // periods itself (5 here), or the stall was its own (or its host's), not the controller's.
  GatewayRig r;
  r.plant.start(1, 1, r.clock, 7);
  r.home();
  ASSERT_EQ(r.plant.mode(), PlantMode::Running);
  r.plant.offer({1, 0, 3.0, 2.0, 7}, r.clock);
  r.tick();                                       // 1 tick since the command
  EXPECT_FALSE(r.plant.watchdog(r.clock + 1.0));  // a second later, but the plant did not tick
  for (int i = 0; i < 4; ++i) r.tick();
  EXPECT_TRUE(r.plant.watchdog(r.clock + 0.001));
}

}  // namespace
}  // namespace pam::services
