// Issue 24: every stop path ends in the one safe output (counted by the fake backend), and with a
// durable safety record (a real rig) a latched fault and "the rig may be moving" outlive the
// process: a start that finds "armed" latches "plant process lost", only clear-fault removes it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "plant_service_fixtures.hpp"
#include "services/plant/gateway_backend.hpp"
#include "services/plant/safety_record.hpp"

namespace pam::services {
namespace {

using namespace plant_test;

std::string record_path(const std::string& name) {
  const std::string d = std::string(PAM_TEST_DATA_DIR) + "/plant_safety_" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d + "/plant.safety";
}

config::Experiment realtime() { return ten_samples({"plant.clock=realtime", "plant.watchdog=1"}); }

TEST(SafetyFile, ArmLatchAndClearAreReadBackByTheNextProcess) {
  const std::string path = record_path("file");
  SafetyFile f(path);
  EXPECT_EQ(f.load().kind, SafetyState::Kind::Clear);  // no file: nothing latched
  ASSERT_TRUE(f.arm(7)) << f.error();
  SafetyState s = SafetyFile(path).load();
  EXPECT_EQ(s.kind, SafetyState::Kind::Armed);
  EXPECT_EQ(s.iteration, 7u);
  ASSERT_TRUE(f.latch(msg::SAFE_RIG_FAULT, "sample 3: sensor stuck\nsecond line"));
  s = SafetyFile(path).load();
  EXPECT_EQ(s.kind, SafetyState::Kind::Fault);
  EXPECT_EQ(s.reason, msg::SAFE_RIG_FAULT);
  EXPECT_EQ(s.text, "sample 3: sensor stuck\nsecond line");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));  // replaced by a rename
  ASSERT_TRUE(f.clear());
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_EQ(SafetyFile(path).load().kind, SafetyState::Kind::Clear);
}

TEST(SafetyFile, ADamagedRecordReadsAsAFaultAndAnUnwritableFolderIsAnError) {
  const std::string path = record_path("damaged");
  std::ofstream(path) << "garbage\n";
  const SafetyState s = SafetyFile(path).load();
  EXPECT_EQ(s.kind, SafetyState::Kind::Fault);
  EXPECT_NE(s.text.find("is damaged (first line 'garbage')"), std::string::npos) << s.text;
  SafetyFile nowhere("/nonexistent-folder-of-pam/plant.safety");
  EXPECT_FALSE(nowhere.arm(1));
  EXPECT_NE(nowhere.error().find("cannot write /nonexistent-folder-of-pam/plant.safety.tmp"), std::string::npos)
      << nowhere.error();
}

TEST(PlantSafety, TheRecordIsArmedWhileMovingAndGoneOnceTheIterationIsDone) {
  const std::string path = record_path("armed");
  SafetyFile f(path);
  FakeRig r(ten_samples(), &f);
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START, 4)), 0.0);
  EXPECT_EQ(SafetyFile(path).load().kind, SafetyState::Kind::Armed);
  EXPECT_EQ(SafetyFile(path).load().iteration, 4u);
  const int safe_before = r.backend.safe_outputs;
  for (std::uint64_t n = 0; n < 10; ++n) r.service.on_command(wire::from_wire(command(1, 4, n)), 0.0);
  EXPECT_EQ(r.service.core().mode(), PlantMode::Done);
  EXPECT_EQ(r.backend.safe_outputs, safe_before + 1);  // the end of the run: the safe output
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(PlantSafety, SigtermWritesTheSafeOutputSaysSoAndRemovesTheRecord) {
  const std::string path = record_path("sigterm");
  SafetyFile f(path);
  FakeRig r(realtime(), &f);
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 0.0);
  ASSERT_TRUE(std::filesystem::exists(path));
  const int safe_before = r.backend.safe_outputs;
  LogCapture log;
  r.service.stop();  // what pam-plant does on SIGTERM/SIGINT
  EXPECT_EQ(r.backend.safe_outputs, safe_before + 1);
  EXPECT_EQ(log.text().rfind("info: safe output written: both valves at the preload u_o = 2.5 V\n", 0), 0u)
      << log.text();
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(PlantSafety, AbortWhileHomingGoesSafeAndIsNotLatched) {
  const std::string path = record_path("abort_homing");
  SafetyFile f(path);
  FakeRig r(realtime(), &f);
  r.backend.homing_ticks = 100;
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 0.0);
  r.service.poll(kPeriod);
  ASSERT_EQ(r.service.core().mode(), PlantMode::Homing);
  const int safe_before = r.backend.safe_outputs;
  r.service.on_trial(wire::from_wire(trial(2, msg::TRIAL_ABORT)), 2 * kPeriod);
  EXPECT_EQ(r.backend.safe_outputs, safe_before + 1);
  EXPECT_EQ(r.port.status().state(), msg::PLANT_SAFE);
  EXPECT_EQ(r.port.status().safe_reason(), msg::SAFE_ABORTED);
  EXPECT_FALSE(r.service.core().latched());
  EXPECT_FALSE(std::filesystem::exists(path));
  r.service.on_trial(wire::from_wire(trial(3, msg::TRIAL_START)), 3 * kPeriod);  // the next start homes again
  EXPECT_EQ(r.port.status().state(), msg::PLANT_HOMING);
}

TEST(PlantSafety, FinishWritesTheSafeOutput) {
  FakeRig r(ten_samples());
  ASSERT_TRUE(r.service.open(0.0));
  const int safe_before = r.backend.safe_outputs;
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_FINISH)), 0.0);
  EXPECT_EQ(r.backend.safe_outputs, safe_before + 1);
}

TEST(PlantSafety, AnExceptionOnTheTickThreadEndsInTheSafeOutputAndALatchedFault) {
  const std::string path = record_path("exception");
  SafetyFile f(path);
  FakeRig r(realtime(), &f);
  r.backend.homing_ticks = 5;
  LogCapture log;
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 0.0);
  r.backend.throw_in_home = true;
  const int safe_before = r.backend.safe_outputs;
  r.service.tick_due(kPeriod);  // what pam-plant's tick thread calls
  EXPECT_GE(r.backend.safe_outputs, safe_before + 1);
  EXPECT_TRUE(r.service.failed());  // pam-plant ends (exit 1) and is restarted, still latched
  EXPECT_EQ(r.port.status().state(), msg::PLANT_SAFE);
  EXPECT_EQ(r.port.status().safe_reason(), msg::SAFE_RIG_FAULT);
  const SafetyState s = SafetyFile(path).load();
  EXPECT_EQ(s.kind, SafetyState::Kind::Fault);
  EXPECT_EQ(s.text, "internal error in pam-plant: a test hook threw on the tick thread");
  EXPECT_NE(log.text().find("critical: internal error: a test hook threw on the tick thread"), std::string::npos)
      << log.text();
}

TEST(PlantSafety, ALatchedRigFaultIsOnDiskBeforeItsStatusGoesOut) {
  const std::string path = record_path("latched_first");
  SafetyFile f(path);
  FakeRig r(ten_samples(), &f);
  r.backend.fault_after = 2;
  std::vector<SafetyState::Kind> on_disk;
  r.port.on_status = [&](const msg::TrialStatus& s) {
    if (s.state() == msg::PLANT_SAFE) on_disk.push_back(SafetyFile(path).load().kind);
  };
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 0.0);
  r.service.on_command(wire::from_wire(command(1, 1, 0)), 0.0);
  r.service.on_command(wire::from_wire(command(1, 1, 1)), 0.0);
  r.service.report(0.0);
  ASSERT_FALSE(on_disk.empty());
  EXPECT_EQ(on_disk.front(), SafetyState::Kind::Fault);
}

TEST(PlantSafety, ARestartThatFindsArmedLatchesProcessLostUntilClearFault) {
  const std::string path = record_path("process_lost");
  {
    SafetyFile f(path);
    ASSERT_TRUE(f.arm(3));  // the last process was killed while iteration 3 moved
  }
  SafetyFile f(path);
  FakeRig r(realtime(), &f);
  LogCapture log;
  ASSERT_TRUE(r.service.open(0.0));
  EXPECT_EQ(r.port.status().state(), msg::PLANT_SAFE);
  EXPECT_EQ(r.port.status().safe_reason(), msg::SAFE_PROCESS_LOST);
  ASSERT_FALSE(r.port.record.faults.empty());
  EXPECT_EQ(r.port.record.faults[0].rfind("latched: plant process lost: the last pam-plant ended without a clean stop "
                                          "while iteration 3 was homing or running",
                                          0),
            0u)
      << r.port.record.faults[0];
  EXPECT_NE(log.text().find("error: latched from before this process: plant process lost"), std::string::npos)
      << log.text();
  EXPECT_EQ(SafetyFile(path).load().reason, msg::SAFE_PROCESS_LOST);  // the record now holds the fault
  // A start is refused: no homing, the safe output again.
  const int safe_before = r.backend.safe_outputs;
  r.service.on_trial(wire::from_wire(trial(5, msg::TRIAL_START, 3)), 0.1);
  EXPECT_EQ(r.backend.resets, 0);
  EXPECT_EQ(r.backend.safe_outputs, safe_before + 1);
  EXPECT_EQ(r.port.status().state(), msg::PLANT_SAFE);
  EXPECT_EQ(r.port.status().safe_reason(), msg::SAFE_PROCESS_LOST);
  // A stop keeps it (nothing was cleared), so does the next process.
  r.service.stop();
  EXPECT_EQ(SafetyFile(path).load().kind, SafetyState::Kind::Fault);
  FakeRig again(realtime(), &f);
  ASSERT_TRUE(again.service.open(0.0));
  EXPECT_EQ(again.port.status().safe_reason(), msg::SAFE_PROCESS_LOST);
  // The operator's clear: SAFE_NONE, the record gone, the next start homes.
  again.service.on_operator(wire::from_wire(clear_fault(1)), 0.2);
  EXPECT_EQ(again.port.status().state(), msg::PLANT_IDLE);
  EXPECT_EQ(again.port.status().safe_reason(), msg::SAFE_NONE);
  EXPECT_FALSE(std::filesystem::exists(path));
  again.service.on_trial(wire::from_wire(trial(6, msg::TRIAL_START, 3)), 0.3);
  EXPECT_EQ(again.backend.resets, 1);
  EXPECT_EQ(again.port.status().state(), msg::PLANT_RUNNING);
}

TEST(PlantSafety, ARecordedRigFaultIsLatchedAgainByTheNextProcess) {
  const std::string path = record_path("fault_again");
  {
    SafetyFile f(path);
    ASSERT_TRUE(f.latch(msg::SAFE_RIG_FAULT, "sample 9: the angle jumped by 0.5 rad"));
  }
  SafetyFile f(path);
  FakeRig r(realtime(), &f);
  ASSERT_TRUE(r.service.open(0.0));
  EXPECT_EQ(r.port.status().state(), msg::PLANT_SAFE);
  EXPECT_EQ(r.port.status().safe_reason(), msg::SAFE_RIG_FAULT);
  EXPECT_EQ(r.port.record.faults.at(0), "latched: sample 9: the angle jumped by 0.5 rad");
  r.service.on_trial(wire::from_wire(trial(2, msg::TRIAL_START)), 0.1);
  EXPECT_EQ(r.backend.resets, 0);
}

TEST(PlantSafety, TheWatchdogOfAControllerThatStoppedIsNotLatched) {
  const std::string path = record_path("watchdog");
  SafetyFile f(path);
  FakeRig r(ten_samples(), &f);
  ASSERT_TRUE(r.service.open(10.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 10.0);
  r.service.poll(10.6);  // the deadline is 0.5 s
  EXPECT_EQ(r.port.status().safe_reason(), msg::SAFE_WATCHDOG);
  EXPECT_FALSE(r.service.core().latched());
  EXPECT_FALSE(std::filesystem::exists(path));                            // safe output written: nothing to latch
  r.service.on_trial(wire::from_wire(trial(2, msg::TRIAL_START)), 10.7);  // the controller's rerun, at once
  EXPECT_EQ(r.port.status().state(), msg::PLANT_RUNNING);
}

TEST(PlantSafety, ARecordThatCannotBeWrittenStopsTheStartAsALatchedFaultAnOperatorCanClear) {
  SafetyFile nowhere("/nonexistent-folder-of-pam/plant.safety");
  FakeRig r(realtime(), &nowhere);
  ASSERT_TRUE(r.service.open(0.0));
  r.service.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), 0.0);
  EXPECT_EQ(r.backend.resets, 0);  // nothing moved
  EXPECT_EQ(r.port.status().state(), msg::PLANT_SAFE);
  EXPECT_EQ(r.port.status().safe_reason(), msg::SAFE_RIG_FAULT);
  EXPECT_TRUE(r.service.core().latched());
  EXPECT_EQ(
      r.service.core().reason().rfind("cannot record that the rig moves (cannot write /nonexistent-folder-of-pam/", 0),
      0u)
      << r.service.core().reason();
  // clear-fault cannot remove a record in a folder that is not there either: it says so, stays latched.
  r.service.on_operator(wire::from_wire(clear_fault(1)), 0.1);
  EXPECT_TRUE(r.service.core().latched());
  ASSERT_FALSE(r.port.record.faults.empty());
  EXPECT_NE(
      r.port.record.faults.back().find("clear-fault failed: cannot sync the folder of /nonexistent-folder-of-pam/"),
      std::string::npos)
      << r.port.record.faults.back();
}

TEST(PlantSafety, OnlyTheGatewayKeepsADurableRecord) {
  const auto e = realtime();
  EXPECT_FALSE(SimBackend(e).real_rig());
  auto g = ten_samples({"plant.backend=gateway", "plant.clock=realtime", "gateway.module_watchdog_register=4096",
                        "gateway.module_watchdog_unit=0.1"});
  EXPECT_TRUE(GatewayBackend(g).real_rig());
}

}  // namespace
}  // namespace pam::services
