// pam-controller's per-iteration work apart from DDS: profile widths, the previous profile, and
// iterations run on states of a PamPlant that match pam-sim's runner exactly.
#include "services/controller/controller_core.hpp"

#include <gtest/gtest.h>

#include "support/metrics_expect.hpp"

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "math/law_factory.hpp"
#include "math/pam_plant.hpp"
#include "sim/sim_runner.hpp"

namespace pam::services {
namespace {

config::Experiment experiment(const std::string& law, const std::string& duration = "0.001") {
  return config::load_experiment("", {"trial.duration=" + duration, "trial.period=0.0001", "law.name=" + law});
}

using testing_support::expect_same_metrics;

void expect_same_row(const sim::TraceSample& a, const sim::TraceSample& b) {
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.x1, b.x1);
  EXPECT_EQ(a.x2, b.x2);
  EXPECT_EQ(a.x1d, b.x1d);
  EXPECT_EQ(a.x2d, b.x2d);
  EXPECT_EQ(a.e1, b.e1);
  EXPECT_EQ(a.e2, b.e2);
  EXPECT_EQ(a.s, b.s);
  EXPECT_EQ(a.s_phi, b.s_phi);
  EXPECT_EQ(a.u1, b.u1);
  EXPECT_EQ(a.u2, b.u2);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.u_l, b.u_l);
  EXPECT_EQ(a.u_r, b.u_r);
}

class RowSink final : public sim::SimSink {
 public:
  void sample(const sim::TraceSample& row) override { rows.push_back(row); }
  std::vector<sim::TraceSample> rows;
};

// Iteration k of the controller on a PamPlant, as the plant service would drive it.
struct Driven {
  math::IterationMetrics metrics;
  std::vector<sim::TraceSample> rows;
};
Driven drive(ControllerCore& c, const config::Experiment& e, std::uint32_t k) {
  math::PamPlant plant(e.plant);
  plant.reset(e.trial.seed, k);
  c.begin(k);
  Driven d;
  for (std::uint64_t n = 0; n < c.samples(); ++n) {
    EXPECT_EQ(c.next_sample(), n);
    const sim::ControlSample s = c.step(n, plant.state());
    d.rows.push_back(s.row);
    plant.step(s.valves.u_l, s.valves.u_r, e.trial.period, n);
  }
  EXPECT_EQ(c.next_sample(), c.samples());
  d.metrics = c.finish();
  return d;
}

TEST(ControllerCore, BlfProfileHasFiftyFiveValuesPerSample) {
  const ControllerCore c(experiment("blf"));
  EXPECT_EQ(c.width(), 4u + 49u + 2u);
  EXPECT_EQ(c.samples(), 10u);
  EXPECT_STREQ(c.law_name(), "blf");
  EXPECT_EQ(c.previous().size(), 10u * 55u);
}

TEST(ControllerCore, PdIlcProfileHasOneValuePerSample) {
  const ControllerCore c(experiment("pd-ilc"));
  EXPECT_EQ(c.width(), 1u);
  EXPECT_STREQ(c.law_name(), "pd-ilc");
  EXPECT_EQ(c.previous().size(), 10u);
}

TEST(ControllerCore, ThePreviousProfileIsAllZerosBeforeTheFirstIteration) {
  const ControllerCore c(experiment("blf"));
  EXPECT_EQ(c.previous(), std::vector<double>(10u * 55u, 0.0));
  EXPECT_EQ(c.current(), std::vector<double>(10u * 55u, 0.0));
}

TEST(ControllerCore, SetPreviousWithTheWrongSizeThrows) {
  ControllerCore c(experiment("blf"));
  EXPECT_THROW(c.set_previous(std::vector<double>(10u * 55u - 1u, 1.0)), std::runtime_error);
  EXPECT_THROW(c.set_previous(std::vector<double>(10u * 55u + 55u, 1.0)), std::runtime_error);
  EXPECT_THROW(c.set_previous({}), std::runtime_error);
  EXPECT_EQ(c.previous(), std::vector<double>(10u * 55u, 0.0));  // unchanged
}

TEST(ControllerCore, SetPreviousWithTheRightSizeIsKept) {
  ControllerCore c(experiment("pd-ilc"));
  const std::vector<double> p{1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  c.set_previous(p);
  EXPECT_EQ(c.previous(), p);
}

TEST(ControllerCore, SkippedSamplesKeepThePreviousProfileAndTheNextStepIsAtItsOwnIndex) {
  const config::Experiment e = experiment("blf", "0.002");  // 20 samples
  ControllerCore c(e);
  const std::size_t w = c.width();
  std::vector<double> prev(c.samples() * w);
  for (std::size_t i = 0; i < prev.size(); ++i) prev[i] = 0.001 * static_cast<double>(i);
  c.set_previous(prev);
  c.begin(2);
  math::PamPlant plant(e.plant);
  plant.reset(e.trial.seed, 2);
  for (std::uint64_t n = 0; n < 5; ++n) c.step(n, plant.state());
  c.skip_to(9);  // samples 5..8: the plant slept through them
  EXPECT_EQ(c.next_sample(), 9u);
  EXPECT_EQ(c.skipped(), 4u);
  const sim::ControlSample at9 = c.step(9, plant.state());
  EXPECT_DOUBLE_EQ(at9.row.t, 9 * e.trial.period);  // the law heard sample 9's time, not sample 5's
  c.skip_to(c.samples());                           // the last ones too (the plant was done)
  EXPECT_EQ(c.skipped(), 4u + 10u);
  const math::IterationMetrics m = c.finish();
  EXPECT_EQ(m.samples, 6u);  // the metrics are over the samples answered
  for (std::size_t n = 5; n < 9; ++n)
    for (std::size_t j = 0; j < w; ++j) EXPECT_EQ(c.current()[n * w + j], prev[n * w + j]) << n << "," << j;
  for (std::size_t n = 10; n < c.samples(); ++n) EXPECT_EQ(c.current()[n * w], prev[n * w]) << n;
  bool learned_at_9 = false;  // sample 9's row moved (the law's update there)
  for (std::size_t j = 0; j < w; ++j) learned_at_9 = learned_at_9 || c.current()[9 * w + j] != prev[9 * w + j];
  EXPECT_TRUE(learned_at_9);
  EXPECT_THROW(c.skip_to(c.samples() + 1), std::out_of_range);
  c.begin(3);
  EXPECT_EQ(c.skipped(), 0u);  // counted per iteration
}

class ControllerMatchesSim : public ::testing::TestWithParam<const char*> {};

TEST_P(ControllerMatchesSim, OneIterationOnAPamPlantGivesTheMetricsRowsAndProfileOfSimRunner) {
  const config::Experiment e = experiment(GetParam(), "0.02");
  const auto reference = config::make_reference(e);
  const auto law = math::make_law(e.law);
  sim::SimRunner runner(e.plant, *law, *reference, e.trial, e.metrics_params());
  const std::size_t size = e.trial.samples() * static_cast<std::size_t>(law->profile_width());
  const std::vector<double> zeros(size, 0.0);
  std::vector<double> next(size, 0.0);
  RowSink sink;
  const sim::IterationResult expected = runner.run_iteration(1, zeros.data(), next.data(), &sink);
  ASSERT_FALSE(expected.diverged);

  ControllerCore c(e);
  ASSERT_EQ(static_cast<std::size_t>(c.width()), static_cast<std::size_t>(law->profile_width()));
  const Driven d = drive(c, e, 1);
  expect_same_metrics(d.metrics, expected.metrics);
  EXPECT_EQ(d.metrics.samples, 200u);
  ASSERT_EQ(d.rows.size(), sink.rows.size());
  for (std::size_t n = 0; n < d.rows.size(); ++n) {
    SCOPED_TRACE("sample " + std::to_string(n));
    expect_same_row(d.rows[n], sink.rows[n]);
  }
  EXPECT_EQ(c.current(), next);
  EXPECT_NE(c.current(), zeros);  // the law learned something
}

TEST_P(ControllerMatchesSim, AnIterationFromALoadedProfileMatchesSimRunner) {
  // A restarted controller: iteration 2 from the profile of iteration 1 served by pam-memory.
  const config::Experiment e = experiment(GetParam(), "0.02");
  const auto reference = config::make_reference(e);
  const auto law = math::make_law(e.law);
  sim::SimRunner runner(e.plant, *law, *reference, e.trial, e.metrics_params());
  const std::size_t size = e.trial.samples() * static_cast<std::size_t>(law->profile_width());
  const std::vector<double> zeros(size, 0.0);
  std::vector<double> first(size, 0.0), second(size, 0.0);
  runner.run_iteration(1, zeros.data(), first.data(), nullptr);
  const sim::IterationResult expected = runner.run_iteration(2, first.data(), second.data(), nullptr);

  ControllerCore c(e);
  c.set_previous(first);
  const Driven d = drive(c, e, 2);
  expect_same_metrics(d.metrics, expected.metrics);
  EXPECT_EQ(c.current(), second);
}

TEST_P(ControllerMatchesSim, ARerunOfAnIterationGivesTheSameResult) {
  const config::Experiment e = experiment(GetParam(), "0.02");
  ControllerCore c(e);
  // Interrupted halfway, then run again from the start.
  math::PamPlant plant(e.plant);
  plant.reset(e.trial.seed, 1);
  c.begin(1);
  for (std::uint64_t n = 0; n < c.samples() / 2; ++n) {
    const sim::ControlSample s = c.step(n, plant.state());
    plant.step(s.valves.u_l, s.valves.u_r, e.trial.period, n);
  }
  const Driven rerun = drive(c, e, 1);
  const std::vector<double> profile = c.current();

  ControllerCore fresh(e);
  const Driven once = drive(fresh, e, 1);
  expect_same_metrics(rerun.metrics, once.metrics);
  EXPECT_EQ(profile, fresh.current());
}

TEST_P(ControllerMatchesSim, AdvanceMakesTheFinishedIterationThePrevious) {
  const config::Experiment e = experiment(GetParam(), "0.02");
  ControllerCore c(e);
  drive(c, e, 1);
  const std::vector<double> learned = c.current();
  c.advance();
  EXPECT_EQ(c.previous(), learned);
}

INSTANTIATE_TEST_SUITE_P(Laws, ControllerMatchesSim, ::testing::Values("blf", "unconstrained", "fixed-layer", "pd-ilc"),
                         testing_support::law_param_name);

}  // namespace
}  // namespace pam::services
