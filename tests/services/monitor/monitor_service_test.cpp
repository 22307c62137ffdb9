// pam-monitor's loop apart from DDS: the telemetry of a pam-sim run, in wire batches, prints the
// table row of each iteration with pam-sim's J; a controller report that disagrees is counted;
// a service not heard for 3 s is reported silent, and back when it speaks again.
#include "services/monitor/monitor_service.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "math/law_factory.hpp"
#include "services/common/wire.hpp"
#include "sim/sim_runner.hpp"

namespace pam::services {
namespace {

namespace fs = std::filesystem;

config::Experiment short_experiment() {
  return config::load_experiment("", {"trial.duration=0.02", "trial.period=0.0001", "trial.iterations=1"});
}

class RowSink final : public sim::SimSink {
 public:
  void sample(const sim::TraceSample& row) override { rows.push_back(row); }
  std::vector<sim::TraceSample> rows;
};

std::string contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char buf[256];
  while (std::fgets(buf, sizeof buf, f)) s += buf;
  return s;
}

class MonitorServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(PAM_TEST_DATA_DIR) /
           ("monitor_service_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    table_ = std::tmpfile();
    ASSERT_NE(table_, nullptr);
  }
  void TearDown() override {
    std::fclose(table_);
    fs::remove_all(dir_);
  }
  fs::path dir_;
  std::FILE* table_ = nullptr;
};

TEST_F(MonitorServiceTest, TelemetryBatchesOfAnIterationPrintItsRowWithPamSimsJ) {
  const config::Experiment e = short_experiment();
  const auto reference = config::make_reference(e);
  const auto law = math::make_law(e.law);
  sim::SimRunner runner(e.plant, *law, *reference, e.trial, e.metrics_params());
  RowSink sink;
  const auto results = runner.run(&sink);
  ASSERT_EQ(sink.rows.size(), 200u);

  MonitorService m(e, dir_.string(), false, 0.0, nullptr, table_);
  msg::ControllerTelemetry batch;
  batch.iteration(1);
  for (std::size_t n = 0; n < sink.rows.size(); ++n) {
    TelemetrySample s;
    s.iteration = 1;
    s.sample = n;
    s.row = sink.rows[n];
    wire::to_wire(s, batch.rows()[batch.count()]);
    batch.count(batch.count() + 1);
    if (batch.count() == msg::TELEMETRY_ROWS) {
      wire::for_each_sample(batch, [&](const TelemetrySample& t) { m.on_telemetry(t); });
      batch.count(0);
    }
  }
  ASSERT_EQ(m.core().rows().size(), 1u);
  EXPECT_EQ(m.core().rows().at(1).J, results[0].metrics.J);
  char j[32];
  std::snprintf(j, sizeof j, "%10.4g", results[0].metrics.J);
  const std::string table = contents(table_);
  EXPECT_NE(table.find("thm(29)"), std::string::npos);  // the header
  EXPECT_NE(table.find(j), std::string::npos) << table;
  EXPECT_TRUE(fs::exists(dir_ / "summary.csv"));

  // The controller's report of the same iteration agrees; a different J is a mismatch.
  math::IterationMetrics reported = results[0].metrics;
  m.on_summary(wire::from_wire(wire::to_wire(reported)));
  EXPECT_EQ(m.mismatches(), 0u);
  reported.J *= 1.5;
  m.on_summary(wire::from_wire(wire::to_wire(reported)));
  EXPECT_EQ(m.mismatches(), 1u);
}

TEST_F(MonitorServiceTest, AServiceNotHeardForThreeSecondsIsSilentUntilItSpeaks) {
  MonitorService m(short_experiment(), dir_.string(), false, 0.0, nullptr, table_);
  msg::Health h = wire::to_wire(HealthView{"memory", 42, to_wire(HealthKind::Alive), 0, "alive"});
  m.on_health(wire::from_wire(h), 10.0);
  m.check_silence(12.9);
  EXPECT_FALSE(m.silent("memory"));
  m.check_silence(13.1);
  EXPECT_TRUE(m.silent("memory"));
  m.on_health(wire::from_wire(h), 14.0);
  EXPECT_FALSE(m.silent("memory"));
  EXPECT_FALSE(m.silent("plant"));  // never heard: not reported
}

TEST_F(MonitorServiceTest, EachPlantStatusReplacesTheProgressFileThatPamctlRunShows) {
  MonitorService m(short_experiment(), dir_.string(), false, 0.0, nullptr, table_);
  auto progress = [&] {
    std::ifstream in(dir_ / "progress.txt");
    std::string line;
    std::getline(in, line);
    return line;
  };
  PlantView p;
  p.state = to_wire(PlantMode::Running);
  p.iteration = 2;
  p.samples_done = 150;
  p.samples_total = 200;
  m.on_status(wire::from_wire(wire::to_wire(p)));
  EXPECT_EQ(progress(), "2 150 200 running");
  p.state = to_wire(PlantMode::Done);
  p.samples_done = 200;
  m.on_status(wire::from_wire(wire::to_wire(p)));
  EXPECT_EQ(progress(), "2 200 200 done");
  EXPECT_FALSE(fs::exists(dir_ / ".progress.txt"));  // written aside, then renamed
}

TEST_F(MonitorServiceTest, TheLivePageGetsThePlantStoreAndHealthAsTheWireSaysThem) {
  LiveSettings s;
  s.samples = 200;
  s.points = 100;
  LiveFeed feed(s);
  MonitorService m(short_experiment(), dir_.string(), false, 0.0, &feed, table_);
  PlantView p;
  p.state = to_wire(PlantMode::Safe);
  p.safe_reason = to_wire(SafeReason::Watchdog);
  p.safe_events = 1;
  p.iteration = 3;
  m.on_status(wire::from_wire(wire::to_wire(p)));
  StoreView st;
  st.database = "runs/memory.sqlite";
  st.latest_iteration = 2;
  m.on_store(wire::from_wire(wire::to_wire(st)));
  m.on_health(wire::from_wire(wire::to_wire(HealthView{"plant", 7, to_wire(HealthKind::Fault), 3, "went safe"})), 1.0);
  math::IterationMetrics unseen;  // a row the monitor never saw on the wire: marked on the page and in a file
  unseen.iteration = 1;
  unseen.J = 0.01;
  m.on_summary(wire::from_wire(wire::to_wire(unseen)));
  EXPECT_TRUE(fs::exists(dir_ / "summary_unverified.txt"));
  FeedCursor cursor;
  const std::optional<std::string> update = feed.update(cursor, 1.5);
  ASSERT_TRUE(update.has_value());
  const std::string& json = *update;
  EXPECT_NE(json.find("\"watchdog\""), std::string::npos) << json;
  EXPECT_NE(json.find("runs/memory.sqlite"), std::string::npos) << json;
  EXPECT_NE(json.find("went safe"), std::string::npos) << json;
  EXPECT_NE(json.find("\"recomputed\":[false]"), std::string::npos) << json;
}

}  // namespace
}  // namespace pam::services
