// pam-plant's realtime hot path allocates nothing: over a whole iteration of the simulated plant,
// every valve command offered (PlantService::on_command, the listener's work) and every tick
// (PlantService::tick_due, the tick thread's work: the held command applied, the plant stepped,
// the state published, the timing recorded, the watchdog) is counted by tests/support/counting_alloc.cpp.
// The port counts what goes out and keeps nothing, as the DDS writer's preallocated history does.
// The log stays silent meanwhile (a LogCapture sees no line between the start and the end).
#include <gtest/gtest.h>

#include "plant_service_fixtures.hpp"
#include "support/counting_alloc.hpp"

#include <vector>

namespace pam::services {
namespace {

using namespace plant_test;  // NOLINT

struct CountingHealth final : HealthSink {
  long ticks = 0, events = 0, faults = 0;
  void tick(std::uint32_t) override { ++ticks; }
  void event(std::uint32_t, const std::string&) override { ++events; }
  void fault(std::uint32_t, const std::string&) override { ++faults; }
};

struct CountingPort final : PlantPort {
  long states = 0, statuses = 0;
  std::uint64_t last_sample = 0;
  CountingHealth health_;
  void send(const PlantSample& s) override {
    ++states;
    last_sample = s.sample;
  }
  void send(const PlantView&) override { ++statuses; }
  HealthSink& health() override { return health_; }
};

TEST(RealtimeAllocation, AWholeIterationOfCommandsAndTicksAllocatesNothing) {
  const config::Experiment e = ten_samples({"plant.clock=realtime", "trial.duration=0.1"});  // 1,000 samples
  SimBackend backend(e.plant);
  CountingPort port;
  PlantService plant(backend, e, port);
  ASSERT_TRUE(plant.open(0.0));
  const double t0 = 1.0;
  plant.on_trial(wire::from_wire(trial(1, msg::TRIAL_START)), t0);  // logs the start: before the counted part
  plant.poll(t0);  // as pam-plant's main thread does after it: Running reported (a status message)
  ASSERT_EQ(plant.core().mode(), PlantMode::Running);
  // The commands are made before: fastddsgen 2.x's message constructors allocate (they register
  // the TypeObjects each time), as the DDS reader's preallocated samples do not.
  std::vector<msg::ValveCommand> commands;
  for (std::uint64_t n = 0; n + 1 < plant.core().samples_total(); ++n) commands.push_back(command(1, 1, n, 2.6, 2.4));
  LogCapture log;
  const test::AllocationCounts before = test::allocation_counts();
  for (std::uint64_t n = 0; n + 1 < plant.core().samples_total(); ++n) {
    const double t = t0 + static_cast<double>(n) * kPeriod;
    plant.on_command(wire::from_wire(commands[n]), t + 0.3 * kPeriod);
    plant.tick_due(t + 1.0 * kPeriod + 1e-7);
  }
  const test::AllocationCounts after = test::allocation_counts();
  EXPECT_EQ(after.news - before.news, 0);
  EXPECT_EQ(after.mallocs - before.mallocs, 0);
  EXPECT_EQ(log.text(), "");  // nothing logged on the hot path
  // It ran for real: every sample ticked in time, each state went out.
  EXPECT_EQ(plant.core().counters().ticks, plant.core().samples_total() - 1);
  EXPECT_EQ(plant.core().counters().late, 0u);
  EXPECT_EQ(plant.response().count(), plant.core().samples_total() - 1);
  EXPECT_EQ(port.last_sample, plant.core().samples_total() - 1);
  EXPECT_EQ(plant.core().mode(), PlantMode::Running);
}

}  // namespace
}  // namespace pam::services
