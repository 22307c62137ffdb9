// Runs iterations of a law on the simulated plant in one process, with no I/O: the reference
// every distributed run is compared with. Samples and per-iteration results go to a sink.
#pragma once

#include <cstdint>
#include <vector>

#include "math/control_law.hpp"
#include "math/metrics.hpp"
#include "math/pam_plant.hpp"
#include "math/reference.hpp"
#include "sim/trial.hpp"

namespace pam::sim {

// One row of a trace (iteration_K.csv).
struct TraceSample {
  double t, x1, x2, x1d, x2d, e1, e2, s, s_phi, u1, u2, u, u_l, u_r;
};

// One sample of the control loop, as pam-sim and pam-controller both run it: the law's step at
// time t from the measured state, then the valve mapping (1). No allocation.
struct ControlSample {
  math::StepOutput out;
  math::ValveVoltages valves;
  TraceSample row;
};
ControlSample control_sample(math::ControlLaw& law, const math::Reference& reference, const math::PamParams& pam,
                             const math::ValveLimits& limits, double t, const math::PlantState& x, const double* prev,
                             double* next) noexcept;
inline math::MetricsSample metrics_sample(const ControlSample& c) noexcept {
  return {c.row.t, c.out.e1, c.out.s, c.out.s_layer, c.out.u, c.valves.clipped, c.out.fault};
}

struct IterationResult {
  math::IterationMetrics metrics;
  bool diverged = false;     // the state left the plant's limits or stopped being finite
  double diverged_at = 0.0;  // time of the sample after which it did [s]
};

class SimSink {
 public:
  virtual ~SimSink() = default;
  virtual void begin_iteration(std::uint32_t /*iteration*/) {}
  virtual void sample(const TraceSample& /*row*/) {}
  virtual void end_iteration(const IterationResult& /*result*/) {}
};

class SimRunner {
 public:
  SimRunner(const math::PlantParams& plant, math::ControlLaw& law, const math::Reference& reference, TrialParams trial,
            math::MetricsParams metrics);

  // Iteration `iteration` (1-based) reading the profile of the iteration before it and writing
  // its own; both have samples() x law.profile_width() doubles.
  IterationResult run_iteration(std::uint32_t iteration, const double* prev, double* next, SimSink* sink);
  // Iterations 1..trial.iterations from an all-zero profile; stops after a diverged iteration.
  std::vector<IterationResult> run(SimSink* sink);
  // The profile of the last iteration run by run().
  const std::vector<double>& profile() const noexcept { return prev_; }

 private:
  math::PamPlant plant_;
  math::ControlLaw& law_;
  const math::Reference& reference_;
  TrialParams trial_;
  math::MetricsAccumulator metrics_;
  std::vector<double> prev_, next_;
};

}  // namespace pam::sim
