// The short version of tests/bench/long_run.sh: 100 iterations of the shipped robust experiments
// in pam-sim's runner meet the targets of issue 9 on seed 1, and the same experiment without the
// robust keys does not (so the assertions can fail). The 1,000-iteration figures for 10 seeds and
// the other cases are the bench's (common/math/ROBUST_LEARNING.md quotes them).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "math/law_factory.hpp"
#include "sim/sim_runner.hpp"

namespace pam::sim {
namespace {

std::vector<math::IterationMetrics> run(const std::string& file, std::vector<std::string> sets) {
  sets.push_back("trial.iterations=100");
  const config::Experiment e = config::load_experiment(std::string(PAM_EXPERIMENTS_DIR) + "/" + file, sets);
  const auto reference = config::make_reference(e);
  const auto law = math::make_law(e.law);
  SimRunner runner(e.plant, *law, *reference, e.trial, e.metrics_params());
  std::vector<math::IterationMetrics> rows;
  for (const auto& r : runner.run(nullptr)) rows.push_back(r.metrics);
  return rows;
}

void expect_targets(const std::vector<math::IterationMetrics>& rows, const std::string& what, double e1_limit = 0.01) {
  ASSERT_EQ(rows.size(), 100u) << what;
  const double b_s = 0.25;
  for (const auto& m : rows) {
    EXPECT_LT(m.J, b_s / 2) << what << " iteration " << m.iteration;
    if (m.iteration < 6) continue;
    EXPECT_LT(m.J, b_s / 10) << what << " iteration " << m.iteration;
    EXPECT_LE(m.rms_u, 0.35) << what << " iteration " << m.iteration;
    EXPECT_LE(m.max_abs_u, 2.0) << what << " iteration " << m.iteration;
    EXPECT_LE(m.valve_clipped_samples, 10u) << what << " iteration " << m.iteration;
    EXPECT_LE(m.max_abs_e1_after_settle, e1_limit) << what << " iteration " << m.iteration;
  }
  // No upward trend: the last fifth's mean J against the second fifth's.
  double early = 0, late = 0;
  for (int i = 20; i < 40; ++i) early += rows[static_cast<std::size_t>(i)].J;
  for (int i = 80; i < 100; ++i) late += rows[static_cast<std::size_t>(i)].J;
  EXPECT_LE(late, 1.2 * early) << what;
}

TEST(RobustLearning, Robust1khzMeetsTheTargetsOver100Iterations) {
  expect_targets(run("robust-1khz.yaml", {}), "robust-1khz");
}

TEST(RobustLearning, Robust5msMeetsTheTargetsOver100Iterations) {
  expect_targets(run("robust-5ms.yaml", {}), "robust-5ms");
}

TEST(RobustLearning, Robust1khzMeetsTheTargetsWithDoubledNoise) {
  expect_targets(run("robust-1khz.yaml", {"plant.disturbance.c4=0.4", "trial.seed=7"}), "noise x2, seed 7");
}

TEST(RobustLearning, AnotherReferenceMeetsTheTargetsButTheErrorAfter2sOfItsLargerStartOffset) {
  // Reference 0.3 rad, 4 s. With the Section V start state x1(0) = 0.7..0.8 the start error is
  // 0.4-0.5 rad (0.2-0.3 for Section V): inside the boundary layer s_phi = 0 by (12), nothing is
  // learned there, and e1 decays as e^{-lambda t}: max|e1| after 2 s is 0.010-0.014 rad, above the
  // 0.01 target (ROBUST_LEARNING.md, "What is not met"). Every other target holds.
  expect_targets(run("robust-1khz.yaml", {"reference.amplitude=0.3", "reference.period=4"}), "reference 0.3 rad 4 s",
                 0.015);
  // The same reference with the start offset of Section V (x1(0) = 0.5..0.6): every target.
  expect_targets(
      run("robust-1khz.yaml", {"reference.amplitude=0.3", "reference.period=4", "plant.initial_state.x1=0.5"}),
      "reference 0.3 rad 4 s, start 0.5 rad");
}

TEST(RobustLearning, WithoutTheRobustKeysTheStartSpikeGrows) {
  // The same experiment with law.robust.* back at their defaults: the printed learning. Its
  // max|u| (at the first samples) grows about linearly with the iteration count.
  const auto rows = run("robust-1khz.yaml", {"law.robust.q_cutoff_hz=0", "law.robust.leakage=0"});
  ASSERT_EQ(rows.size(), 100u);
  EXPECT_GT(rows[99].max_abs_u, 2.0);
  EXPECT_GT(rows[99].max_abs_u, 5.0 * rows[0].max_abs_u);
}

}  // namespace
}  // namespace pam::sim
