// pam-monitor's bookkeeping apart from DDS: the telemetry of a pam-sim run, fed sample by sample,
// gives pam-sim's metrics and files; gaps, reruns, and the comparison with the controller's report.
#include "services/monitor/monitor_core.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "io/run_files.hpp"
#include "math/law_factory.hpp"
#include "math/pam_plant.hpp"
#include "sim/sim_runner.hpp"

namespace pam::services {
namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kSamples = 200;  // 20 ms at 0.1 ms

config::Experiment short_experiment() {
  return config::load_experiment("", {"trial.duration=0.02", "trial.period=0.0001", "trial.iterations=2"});
}

// Collects pam-sim's rows, per iteration.
class RowSink final : public sim::SimSink {
 public:
  void begin_iteration(std::uint32_t /*iteration*/) override { rows.emplace_back(); }
  void sample(const sim::TraceSample& row) override { rows.back().push_back(row); }
  std::vector<std::vector<sim::TraceSample>> rows;
};

// A pam-sim run of the experiment: its results and its rows.
struct SimRun {
  explicit SimRun(const config::Experiment& e) {
    const auto reference = config::make_reference(e);
    const auto law = math::make_law(e.law);
    sim::SimRunner runner(e.plant, *law, *reference, e.trial, e.metrics_params());
    results = runner.run(&sink);
  }
  RowSink sink;
  std::vector<sim::IterationResult> results;
  const std::vector<sim::TraceSample>& rows(std::uint32_t iteration) const { return sink.rows.at(iteration - 1); }
};

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::size_t line_count(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

class MonitorCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(PAM_TEST_DATA_DIR) /
           ("monitor_core_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string dir() const { return dir_.string(); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // What the controller publishes for sample n of an iteration.
  TelemetrySample telemetry(std::uint32_t iteration, std::uint64_t n, const sim::TraceSample& row) const {
    TelemetrySample s;
    s.iteration = iteration;
    s.sample = n;
    s.row = row;
    s.clipped = math::valve_map(row.u, e_.plant.pam, e_.plant.valves).clipped;
    s.fault = false;
    return s;
  }
  // Feeds samples [from, to) of an iteration; returns what the last add() returned.
  std::optional<math::IterationMetrics> feed(MonitorCore& m, std::uint32_t iteration, std::uint64_t from,
                                             std::uint64_t to, std::uint64_t skip = kSamples) {
    std::optional<math::IterationMetrics> last;
    for (std::uint64_t n = from; n < to; ++n) {
      if (n == skip) continue;
      last = m.add(telemetry(iteration, n, run_.rows(iteration)[n]));
      if (n + 1 < to) {
        EXPECT_FALSE(last) << "iteration " << iteration << " complete at sample " << n;
      }
    }
    return last;
  }

  fs::path dir_;
  const config::Experiment e_ = short_experiment();
  const SimRun run_{e_};
};

TEST_F(MonitorCoreTest, TheSimRunHasTheExpectedShape) {
  ASSERT_EQ(e_.trial.samples(), kSamples);
  ASSERT_EQ(run_.results.size(), 2u);
  ASSERT_EQ(run_.rows(1).size(), kSamples);
  ASSERT_EQ(run_.rows(2).size(), kSamples);
}

TEST_F(MonitorCoreTest, TelemetryOfASimRunGivesTheSameMetricsAndSummary) {
  MonitorCore m(e_, dir(), false, 0.0);
  for (std::uint32_t k = 1; k <= 2; ++k) {
    const auto done = feed(m, k, 0, kSamples);
    ASSERT_TRUE(done) << "iteration " << k;
    EXPECT_EQ(io::summary_row(*done), io::summary_row(run_.results[k - 1].metrics));
    EXPECT_EQ(done->samples, kSamples);
  }
  EXPECT_EQ(m.gaps(), 0u);
  ASSERT_EQ(m.rows().size(), 2u);
  io::write_summary_csv(path("expected.csv"), {run_.results[0].metrics, run_.results[1].metrics});
  EXPECT_EQ(read_all(path("summary.csv")), read_all(path("expected.csv")));
  EXPECT_FALSE(fs::exists(path("iteration_1.csv")));  // traces off
}

TEST_F(MonitorCoreTest, TracesAreWrittenWithTheTraceStride) {
  MonitorCore m(e_, dir(), true, 3e-4);  // every third sample
  ASSERT_TRUE(feed(m, 1, 0, kSamples));
  {
    io::TraceWriter w(path("expected.csv"));
    for (std::uint64_t n = 0; n < kSamples; n += 3) w.write(run_.rows(1)[n]);
    w.close();
  }
  ASSERT_TRUE(fs::exists(path("iteration_1.csv")));
  EXPECT_EQ(line_count(path("iteration_1.csv")), 1u + 67u);  // header + samples 0, 3, ..., 198
  EXPECT_EQ(read_all(path("iteration_1.csv")), read_all(path("expected.csv")));
  EXPECT_FALSE(fs::exists(path("iteration_2.csv")));
}

TEST_F(MonitorCoreTest, ATracePeriodBelowThePeriodTracesEverySample) {
  MonitorCore m(e_, dir(), true, 0.0);
  ASSERT_TRUE(feed(m, 2, 0, kSamples));
  EXPECT_EQ(line_count(path("iteration_2.csv")), 1u + kSamples);
}

TEST_F(MonitorCoreTest, AGapLeavesThatIterationOutButTheNextIsRecomputed) {
  MonitorCore m(e_, dir(), false, 0.0);
  EXPECT_FALSE(feed(m, 1, 0, kSamples, 57));  // sample 57 lost
  EXPECT_EQ(m.gaps(), 1u);                    // one gap, not one per later sample
  EXPECT_TRUE(m.rows().empty());
  EXPECT_FALSE(fs::exists(path("summary.csv")));
  const auto done = feed(m, 2, 0, kSamples);
  ASSERT_TRUE(done);
  EXPECT_EQ(io::summary_row(*done), io::summary_row(run_.results[1].metrics));
  ASSERT_EQ(m.rows().size(), 1u);
  EXPECT_EQ(m.rows().count(2), 1u);
  io::write_summary_csv(path("expected.csv"), {run_.results[1].metrics});
  EXPECT_EQ(read_all(path("summary.csv")), read_all(path("expected.csv")));
}

TEST_F(MonitorCoreTest, ARerunOfAnIterationRestartsTheAccumulation) {
  MonitorCore m(e_, dir(), false, 0.0);
  EXPECT_FALSE(feed(m, 1, 0, 120));  // the plant went safe at sample 120; iteration 1 again
  const auto done = feed(m, 1, 0, kSamples);
  ASSERT_TRUE(done);
  EXPECT_EQ(io::summary_row(*done), io::summary_row(run_.results[0].metrics));
  EXPECT_EQ(done->samples, kSamples);
  EXPECT_EQ(m.gaps(), 0u);
}

TEST_F(MonitorCoreTest, JoiningMidIterationWaitsForTheNextOne) {
  MonitorCore m(e_, dir(), false, 0.0);
  EXPECT_FALSE(feed(m, 1, 80, kSamples));
  EXPECT_TRUE(m.rows().empty());
  EXPECT_EQ(m.gaps(), 0u);
  const auto done = feed(m, 2, 0, kSamples);
  ASSERT_TRUE(done);
  EXPECT_EQ(io::summary_row(*done), io::summary_row(run_.results[1].metrics));
}

TEST_F(MonitorCoreTest, AReportEqualToTheWireIsAccepted) {
  MonitorCore m(e_, dir(), false, 0.0);
  ASSERT_TRUE(feed(m, 1, 0, kSamples));
  EXPECT_FALSE(m.reported(run_.results[0].metrics));
}

TEST_F(MonitorCoreTest, AReportThatDisagreesWithTheWireGivesAMessage) {
  MonitorCore m(e_, dir(), false, 0.0);
  ASSERT_TRUE(feed(m, 1, 0, kSamples));
  math::IterationMetrics r = run_.results[0].metrics;
  r.J += 0.125;
  const auto msg = m.reported(r);
  ASSERT_TRUE(msg);
  EXPECT_NE(msg->find("iteration 1"), std::string::npos) << *msg;
  EXPECT_NE(msg->find(io::summary_row(r)), std::string::npos) << *msg;
  EXPECT_NE(msg->find(io::summary_row(run_.results[0].metrics)), std::string::npos) << *msg;
}

TEST_F(MonitorCoreTest, AReportOfAnIterationNotSeenFillsTheSummary) {
  MonitorCore m(e_, dir(), false, 0.0);
  ASSERT_TRUE(feed(m, 2, 0, kSamples));
  math::IterationMetrics first = run_.results[0].metrics;  // the monitor started late
  EXPECT_FALSE(m.reported(first));
  EXPECT_EQ(m.rows().size(), 1u);  // recomputed rows only
  io::write_summary_csv(path("expected.csv"), {first, run_.results[1].metrics});
  EXPECT_EQ(read_all(path("summary.csv")), read_all(path("expected.csv")));
}

TEST_F(MonitorCoreTest, ARowNotRecomputedIsListedAsUnverifiedAndSummaryCsvKeepsItsFormat) {
  MonitorCore m(e_, dir(), false, 0.0);
  ASSERT_TRUE(feed(m, 2, 0, kSamples));
  EXPECT_FALSE(fs::exists(path("summary_unverified.txt")));
  EXPECT_FALSE(m.reported(run_.results[1].metrics));  // recomputed: nothing to say
  EXPECT_FALSE(fs::exists(path("summary_unverified.txt")));
  EXPECT_FALSE(m.reported(run_.results[0].metrics));  // iteration 1: never seen on the wire
  EXPECT_FALSE(m.recomputed(1));
  EXPECT_TRUE(m.recomputed(2));
  const std::string text = read_all(path("summary_unverified.txt"));
  EXPECT_NE(text.find("iteration 1: the row in summary.csv is the controller's report"), std::string::npos) << text;
  EXPECT_EQ(text.find("iteration 2"), std::string::npos) << text;
  io::write_summary_csv(path("expected.csv"), {run_.results[0].metrics, run_.results[1].metrics});
  EXPECT_EQ(read_all(path("summary.csv")), read_all(path("expected.csv")));
}

TEST_F(MonitorCoreTest, TheSummaryKeepsTheWireRowOverADisagreeingReport) {
  MonitorCore m(e_, dir(), false, 0.0);
  ASSERT_TRUE(feed(m, 1, 0, kSamples));
  math::IterationMetrics wrong = run_.results[0].metrics;
  wrong.J += 1.0;
  EXPECT_TRUE(m.reported(wrong));
  math::IterationMetrics third = run_.results[1].metrics;
  third.iteration = 3;
  EXPECT_FALSE(m.reported(third));  // rewrites summary.csv
  io::write_summary_csv(path("expected.csv"), {run_.results[0].metrics, third});
  EXPECT_EQ(read_all(path("summary.csv")), read_all(path("expected.csv")));
}

}  // namespace
}  // namespace pam::services
