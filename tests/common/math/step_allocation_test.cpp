// The real-time path allocates nothing: law->step, plant.step, valve_map, reference.at and
// MetricsAccumulator::add over 1000 samples, counted by tests/support/counting_alloc.cpp (the global
// operator new in all forms and, on glibc, malloc/calloc/realloc: Eigen allocates through malloc).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include "math/law_factory.hpp"
#include "math/metrics.hpp"
#include "math/pam_plant.hpp"
#include "math/reference.hpp"

#include "support/counting_alloc.hpp"

namespace pam::math {
namespace {

using Counts = test::AllocationCounts;
Counts counts() { return test::allocation_counts(); }

TEST(AllocationCounter, CountsANewInt) {
  const Counts before = counts();
  int* p = new int(3);
  const Counts after = counts();
  EXPECT_EQ(*p, 3);
  delete p;
  EXPECT_EQ(after.news - before.news, 1);
}

TEST(AllocationCounter, CountsAVectorGrowingAndAMalloc) {
  const Counts before = counts();
  std::vector<double> v;
  v.resize(100);
  v[0] = 1.0;
  void* raw = std::malloc(64);
  const Counts after = counts();
  std::free(raw);
  EXPECT_GE(after.news - before.news, 1);
  if (test::counts_malloc()) {
    EXPECT_GE(after.mallocs - before.mallocs, 1);
  }
  EXPECT_EQ(v[0], 1.0);
}

// 1000 samples of the real-time loop for one law; returns the allocations counted in it.
Counts count_real_time_loop(LawKind kind, bool robust = false) {
  LawParams lp;
  lp.kind = kind;
  lp.adaptive.safeguard = SafeguardMode::Cap;                         // the safeguard branch is exercised too
  if (robust) lp.adaptive.robust = {10.0, 0.001, 0.002, 0.01, true};  // every robust branch, end_iteration too
  const std::unique_ptr<ControlLaw> law = make_law(lp);
  PlantParams pp;
  PamPlant plant(pp);
  const CosineReference reference(0.5, 5.0);
  MetricsAccumulator metrics(MetricsParams{});
  const std::size_t width = static_cast<std::size_t>(law->profile_width());
  const std::size_t samples = 1000;
  std::vector<double> prev(samples * width, 0.01), next(samples * width, 0.0);
  const double period = 2e-4;

  plant.reset(1, 1);
  law->begin_iteration();
  metrics.begin(1);
  const Counts before = counts();
  for (std::size_t k = 0; k < samples; ++k) {
    const double t = static_cast<double>(k) * period;
    StepInput in;
    in.t = t;
    in.x1 = plant.state().x1;
    in.x2 = plant.state().x2;
    in.ref = reference.at(t);
    const StepOutput out = law->step(in, prev.data() + k * width, next.data() + k * width);
    const ValveVoltages v = valve_map(out.u, pp.pam, pp.valves);
    metrics.add({t, out.e1, out.s, out.s_layer, out.u, v.clipped, out.fault});
    plant.step(v.u_l, v.u_r, period, k);
  }
  law->end_iteration(next.data(), samples);  // the work between iterations (Q filter, leakage)
  const Counts after = counts();
  EXPECT_TRUE(plant.state_ok()) << law_name(kind);  // the loop ran for real
  EXPECT_EQ(metrics.result().samples, samples);
  return {after.news - before.news, after.mallocs - before.mallocs};
}

TEST(RealTimeLoop, BlfStepAllocatesNothing) {
  const Counts c = count_real_time_loop(LawKind::Blf);
  EXPECT_EQ(c.news, 0);
  EXPECT_EQ(c.mallocs, 0);
}

TEST(RealTimeLoop, RobustBlfStepAndEndIterationAllocateNothing) {
  const Counts c = count_real_time_loop(LawKind::Blf, true);
  EXPECT_EQ(c.news, 0);
  EXPECT_EQ(c.mallocs, 0);
}

TEST(RealTimeLoop, UnconstrainedStepAllocatesNothing) {
  const Counts c = count_real_time_loop(LawKind::Unconstrained);
  EXPECT_EQ(c.news, 0);
  EXPECT_EQ(c.mallocs, 0);
}

TEST(RealTimeLoop, FixedLayerStepAllocatesNothing) {
  const Counts c = count_real_time_loop(LawKind::FixedLayer);
  EXPECT_EQ(c.news, 0);
  EXPECT_EQ(c.mallocs, 0);
}

TEST(RealTimeLoop, PdIlcStepAllocatesNothing) {
  const Counts c = count_real_time_loop(LawKind::PdIlc);
  EXPECT_EQ(c.news, 0);
  EXPECT_EQ(c.mallocs, 0);
}

TEST(RealTimeLoop, TableReferenceLookupAllocatesNothing) {
  const TableReference reference({0.0, 0.5, 1.0, 1.5}, {0.0, 0.2, 0.1, -0.3});
  double sum = 0.0;
  const Counts before = counts();
  for (int k = 0; k < 1000; ++k) sum += reference.at(0.0015 * k).x1d;
  const Counts after = counts();
  EXPECT_EQ(after.news - before.news, 0);
  EXPECT_EQ(after.mallocs - before.mallocs, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace pam::math
