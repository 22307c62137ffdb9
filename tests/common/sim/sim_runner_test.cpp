// The in-process runner: short runs of the Section V experiment.
#include "sim/sim_runner.hpp"

#include <gtest/gtest.h>

#include "support/metrics_expect.hpp"

#include <cmath>
#include <memory>
#include <vector>

#include "config/experiment_config.hpp"
#include "math/law_factory.hpp"

namespace pam::sim {
namespace {

// Section V with a 0.5 s trial at 0.2 ms, 3 iterations.
config::Experiment short_experiment() {
  config::Experiment e;
  config::set_value(e, "trial.duration", "0.5");
  config::set_value(e, "trial.period", "2e-4");
  config::set_value(e, "trial.iterations", "3");
  config::validate(e);
  return e;
}

// Owns everything a runner refers to.
struct Rig {
  explicit Rig(const config::Experiment& experiment)
      : e(experiment),
        reference(config::make_reference(e)),
        law(math::make_law(e.law)),
        runner(e.plant, *law, *reference, e.trial, e.metrics_params()) {}
  config::Experiment e;
  std::unique_ptr<math::Reference> reference;
  std::unique_ptr<math::ControlLaw> law;
  SimRunner runner;
  std::size_t profile_size() const { return e.trial.samples() * static_cast<std::size_t>(law->profile_width()); }
};

class CountingSink final : public SimSink {
 public:
  void begin_iteration(std::uint32_t iteration) override {
    begun.push_back(iteration);
    samples_in_iteration.push_back(0);
  }
  void sample(const TraceSample& row) override {
    ++samples_in_iteration.back();
    last = row;
  }
  void end_iteration(const IterationResult& r) override { ended.push_back(r.metrics.iteration); }
  std::vector<std::uint32_t> begun, ended;
  std::vector<std::size_t> samples_in_iteration;
  TraceSample last{};
};

using testing_support::expect_same_metrics;

TEST(TrialParams, SamplesIsDurationOverPeriodRounded) {
  TrialParams t;
  t.duration = 0.5;
  t.period = 2e-4;
  EXPECT_EQ(t.samples(), 2500u);
  t.duration = 7.0;
  EXPECT_EQ(t.samples(), 35000u);
}

TEST(SimRunner, ShortBlfRunKeepsTheConstraintAndTheTheorem1Bound) {
  Rig rig(short_experiment());
  const std::vector<IterationResult> results = rig.runner.run(nullptr);
  ASSERT_EQ(results.size(), 3u);
  for (const IterationResult& r : results) {
    EXPECT_FALSE(r.diverged) << r.metrics.iteration;
    EXPECT_TRUE(r.metrics.constraint_ok) << "iteration " << r.metrics.iteration << " J = " << r.metrics.J;
    EXPECT_TRUE(r.metrics.theorem_bound_ok) << r.metrics.iteration;
    EXPECT_LT(r.metrics.J, 0.25);
    EXPECT_EQ(r.metrics.samples, 2500u);
    EXPECT_EQ(r.metrics.fault_samples, 0u);
  }
  EXPECT_EQ(results[0].metrics.iteration, 1u);
  EXPECT_EQ(results[2].metrics.iteration, 3u);
}

TEST(SimRunner, SinkSeesEverySampleOfEveryIteration) {
  Rig rig(short_experiment());
  CountingSink sink;
  rig.runner.run(&sink);
  EXPECT_EQ(sink.begun, (std::vector<std::uint32_t>{1, 2, 3}));
  EXPECT_EQ(sink.ended, (std::vector<std::uint32_t>{1, 2, 3}));
  ASSERT_EQ(sink.samples_in_iteration.size(), 3u);
  for (std::size_t n : sink.samples_in_iteration) EXPECT_EQ(n, 2500u);
  // Last sample at t = 2499 * 2e-4 = 0.4998 s; the valves reported are (1) of the u reported.
  EXPECT_NEAR(sink.last.t, 0.4998, 1e-12);
  const math::ValveVoltages v = math::valve_map(sink.last.u, rig.e.plant.pam, rig.e.plant.valves);
  EXPECT_EQ(sink.last.u_l, v.u_l);
  EXPECT_EQ(sink.last.u_r, v.u_r);
}

TEST(SimRunner, AnIterationIsReproducibleFromSeedAndIterationAlone) {
  const config::Experiment e = short_experiment();
  Rig first(e);
  const std::size_t size = first.profile_size();
  std::vector<double> zero(size, 0.0), p1(size, 0.0), a(size, 0.0), b(size, 0.0);
  first.runner.run_iteration(1, zero.data(), p1.data(), nullptr);
  const IterationResult ra = first.runner.run_iteration(2, p1.data(), a.data(), nullptr);
  // A fresh runner and law, given only the stored profile of iteration 1.
  Rig second(e);
  const IterationResult rb = second.runner.run_iteration(2, p1.data(), b.data(), nullptr);
  EXPECT_TRUE(a == b) << "iteration 2 profiles differ";
  expect_same_metrics(ra.metrics, rb.metrics);
  // And run() computes the same iteration 2.
  Rig third(e);
  const std::vector<IterationResult> all = third.runner.run(nullptr);
  ASSERT_GE(all.size(), 2u);
  expect_same_metrics(all[1].metrics, ra.metrics);
}

TEST(SimRunner, RunKeepsTheLastProfile) {
  config::Experiment e = short_experiment();
  config::set_value(e, "trial.iterations", "1");
  Rig rig(e);
  rig.runner.run(nullptr);
  const std::vector<double>& profile = rig.runner.profile();
  ASSERT_EQ(profile.size(), rig.profile_size());
  double norm = 0.0;
  for (double v : profile) norm += v * v;
  EXPECT_GT(norm, 0.0);  // the law learned something from w_{-1} = 0
}

TEST(SimRunner, DifferentSeedsGiveDifferentMetrics) {
  config::Experiment e1 = short_experiment();
  config::set_value(e1, "trial.iterations", "1");
  config::Experiment e2 = e1;
  config::set_value(e2, "trial.seed", "2");
  Rig a(e1), b(e2);
  const auto ra = a.runner.run(nullptr);
  const auto rb = b.runner.run(nullptr);
  ASSERT_EQ(ra.size(), 1u);
  ASSERT_EQ(rb.size(), 1u);
  EXPECT_NE(ra[0].metrics.max_abs_e1, rb[0].metrics.max_abs_e1);
  EXPECT_NE(ra[0].metrics.rms_u, rb[0].metrics.rms_u);
}

TEST(SimRunner, ATinyAngleLimitTripsAtOnceAndStopsTheRun) {
  config::Experiment e = short_experiment();
  config::set_value(e, "plant.x1_limit", "0.01");  // x1(0) >= 0.7
  Rig rig(e);
  const std::vector<IterationResult> results = rig.runner.run(nullptr);
  ASSERT_EQ(results.size(), 1u);  // 3 iterations configured, stopped after the first
  EXPECT_TRUE(results[0].diverged);
  EXPECT_EQ(results[0].diverged_at, 0.0);
  EXPECT_TRUE(std::isinf(results[0].metrics.J));
  EXPECT_FALSE(results[0].metrics.constraint_ok);
  EXPECT_FALSE(results[0].metrics.theorem_bound_ok);
  EXPECT_EQ(results[0].metrics.samples, 1u);
}

TEST(SimRunner, ADivergedIterationKeepsThePreviousProfileAfterTheTrip) {
  config::Experiment e = short_experiment();
  config::set_value(e, "plant.x1_limit", "0.01");
  Rig rig(e);
  const std::size_t size = rig.profile_size();
  const std::size_t width = static_cast<std::size_t>(rig.law->profile_width());
  std::vector<double> prev(size, 0.03), next(size, -7.0);
  const IterationResult r = rig.runner.run_iteration(1, prev.data(), next.data(), nullptr);
  ASSERT_TRUE(r.diverged);
  for (std::size_t i = width; i < size; ++i) ASSERT_EQ(next[i], 0.03) << i;
}

TEST(SimRunner, BlfWithoutSafeguardAtALongPeriodDiverges) {
  // The printed law is high-gain in discrete time (ERRATA): at Ts = 10 ms with unbounded valves
  // it leaves the plant limits.
  config::Experiment e;
  config::set_value(e, "trial.duration", "0.5");
  config::set_value(e, "trial.period", "0.01");
  config::set_value(e, "trial.iterations", "3");
  config::set_value(e, "law.name", "blf");
  config::set_value(e, "law.safeguard.mode", "off");
  config::set_value(e, "valves.v_min", "-1e6");
  config::set_value(e, "valves.v_max", "1e6");
  config::validate(e);
  Rig rig(e);
  const std::vector<IterationResult> results = rig.runner.run(nullptr);
  ASSERT_FALSE(results.empty());
  EXPECT_TRUE(results.back().diverged);
  EXPECT_TRUE(std::isinf(results.back().metrics.J));
  for (std::size_t i = 0; i + 1 < results.size(); ++i) EXPECT_FALSE(results[i].diverged);
}

}  // namespace
}  // namespace pam::sim
