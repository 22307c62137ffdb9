// Benchmarks: one controller step per law (49 rules for the adaptive laws), one plant step, and a
// whole Section V run (15 iterations, default period, no traces). Prints ns per step.
//   build/tests/bench/pam_bench
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "config/experiment_config.hpp"
#include "math/law_factory.hpp"
#include "math/pam_plant.hpp"
#include "math/reference.hpp"
#include "sim/sim_runner.hpp"

namespace {

using namespace pam;

void BM_LawStep(benchmark::State& state, math::LawKind kind) {
  math::LawParams params;
  params.kind = kind;
  const auto law = math::make_law(params);
  const math::CosineReference ref(0.5, 5.0);
  const std::size_t width = static_cast<std::size_t>(law->profile_width());
  const std::size_t samples = 4096;
  std::vector<double> prev(samples * width, 0.01), next(samples * width, 0.0);
  law->begin_iteration();
  std::size_t k = 0;
  double x1 = 0.75, x2 = -0.03;
  for (auto _ : state) {
    const double t = static_cast<double>(k) * 2e-4;
    math::StepInput in{t, x1, x2, ref.at(t)};
    const math::StepOutput out = law->step(in, prev.data() + k * width, next.data() + k * width);
    benchmark::DoNotOptimize(out);
    x1 += 1e-6 * out.u;  // keep the inputs moving
    x2 = -x2;
    if (++k == samples) {
      k = 0;
      law->begin_iteration();
    }
  }
  state.SetLabel(std::to_string(width) + " doubles/sample");
}
BENCHMARK_CAPTURE(BM_LawStep, blf, math::LawKind::Blf);
BENCHMARK_CAPTURE(BM_LawStep, unconstrained, math::LawKind::Unconstrained);
BENCHMARK_CAPTURE(BM_LawStep, fixed_layer, math::LawKind::FixedLayer);
BENCHMARK_CAPTURE(BM_LawStep, pd_ilc, math::LawKind::PdIlc);

void BM_PlantStep(benchmark::State& state) {
  math::PlantParams params;
  params.substeps = static_cast<int>(state.range(0));
  math::PamPlant plant(params);
  plant.reset(1, 1);
  std::uint64_t k = 0;
  for (auto _ : state) {
    const auto v = math::valve_map(0.1 * ((k & 1) ? 1.0 : -1.0), params.pam, params.valves);
    plant.step(v.u_l, v.u_r, 2e-4, k++);
    benchmark::DoNotOptimize(plant.state());
  }
}
BENCHMARK(BM_PlantStep)->Arg(1)->Arg(4);

void BM_Section5Run(benchmark::State& state) {
  config::Experiment e;
  config::validate(e);
  const auto ref = config::make_reference(e);
  for (auto _ : state) {
    const auto law = math::make_law(e.law);
    sim::SimRunner runner(e.plant, *law, *ref, e.trial, e.metrics_params());
    benchmark::DoNotOptimize(runner.run(nullptr));
  }
  state.counters["samples/s"] = benchmark::Counter(static_cast<double>(e.trial.samples() * e.trial.iterations),
                                                   benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Section5Run)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
