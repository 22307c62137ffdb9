#include "sim/sim_runner.hpp"

#include <cmath>
#include <limits>

namespace pam::sim {

std::uint64_t TrialParams::samples() const noexcept {
  return static_cast<std::uint64_t>(std::llround(duration / period));
}

ControlSample control_sample(math::ControlLaw& law, const math::Reference& reference, const math::PamParams& pam,
                             const math::ValveLimits& limits, double t, const math::PlantState& x, const double* prev,
                             double* next) noexcept {
  ControlSample c;
  math::StepInput in;
  in.t = t;
  in.x1 = x.x1;
  in.x2 = x.x2;
  in.ref = reference.at(t);
  c.out = law.step(in, prev, next);
  c.valves = math::valve_map(c.out.u, pam, limits);
  c.row = {t,       x.x1,          x.x2,     in.ref.x1d, in.ref.x2d, c.out.e1,     c.out.e2,
           c.out.s, c.out.s_layer, c.out.u1, c.out.u2,   c.out.u,    c.valves.u_l, c.valves.u_r};
  return c;
}

SimRunner::SimRunner(const math::PlantParams& plant, math::ControlLaw& law, const math::Reference& reference,
                     TrialParams trial, math::MetricsParams metrics)
    : plant_(plant), law_(law), reference_(reference), trial_(trial), metrics_(metrics) {}

IterationResult SimRunner::run_iteration(std::uint32_t iteration, const double* prev, double* next, SimSink* sink) {
  const std::uint64_t n = trial_.samples();
  const std::size_t width = static_cast<std::size_t>(law_.profile_width());
  const math::PamParams& pam = plant_.params().pam;
  const math::ValveLimits& valves = plant_.params().valves;
  IterationResult result;

  plant_.reset(trial_.seed, iteration);
  law_.begin_iteration();
  metrics_.begin(iteration);
  if (sink) sink->begin_iteration(iteration);
  for (std::uint64_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * trial_.period;
    const ControlSample c =
        control_sample(law_, reference_, pam, valves, t, plant_.state(), prev + k * width, next + k * width);
    metrics_.add(metrics_sample(c));
    if (sink) sink->sample(c.row);
    plant_.step(c.valves.u_l, c.valves.u_r, trial_.period, k);
    if (!plant_.state_ok()) {
      result.diverged = true;
      result.diverged_at = t;
      // The rest of this iteration's profile is meaningless; keep the previous one there.
      for (std::size_t i = (k + 1) * width; i < n * width; ++i) next[i] = prev[i];
      break;
    }
  }
  law_.end_iteration(next, n);
  result.metrics = metrics_.result();
  if (result.diverged) {
    result.metrics.J = std::numeric_limits<double>::infinity();
    result.metrics.constraint_ok = false;
    result.metrics.theorem_bound_ok = false;
  }
  if (sink) sink->end_iteration(result);
  return result;
}

std::vector<IterationResult> SimRunner::run(SimSink* sink) {
  const std::size_t size = trial_.samples() * static_cast<std::size_t>(law_.profile_width());
  prev_.assign(size, 0.0);  // w_{-1} = 0, theta_{-1} = 0, rho_{-1} = 0, varrho_{-1} = 0
  next_.assign(size, 0.0);
  std::vector<IterationResult> results;
  for (std::uint32_t i = 1; i <= trial_.iterations; ++i) {
    results.push_back(run_iteration(i, prev_.data(), next_.data(), sink));
    prev_.swap(next_);
    if (results.back().diverged) break;
  }
  return results;
}

}  // namespace pam::sim
