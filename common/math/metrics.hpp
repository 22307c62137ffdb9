// Per-iteration metrics of summary.csv, accumulated sample by sample. The one implementation
// every runner and the monitor use, so their figures cannot disagree.
#pragma once

#include <cstdint>

namespace pam::math {

struct MetricsParams {
  double b_s = 0.25;         // constraint: J < b_s
  double mu = 5.0;           // Theorem 1 bound |s(t)| < |s(0)| e^{-mu t} + b_s
  double settle_time = 2.0;  // max |e1| is also reported for t >= settle_time [s]
};

struct IterationMetrics {
  std::uint32_t iteration = 0;
  double J = 0.0;  // max_t |s_layer|: s_phi, or s_eta for fixed-layer
  bool constraint_ok = true;
  bool theorem_bound_ok = true;
  double max_abs_e1 = 0.0;
  double max_abs_e1_after_settle = 0.0;
  double rms_e1 = 0.0;
  double max_abs_u = 0.0;
  double rms_u = 0.0;
  std::uint64_t valve_clipped_samples = 0;
  std::uint64_t samples = 0;
  std::uint64_t fault_samples = 0;  // samples whose input was not finite
};

struct MetricsSample {
  double t = 0.0;
  double e1 = 0.0;
  double s = 0.0;
  double s_layer = 0.0;
  double u = 0.0;
  bool valve_clipped = false;
  bool fault = false;
};

class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(MetricsParams params) : p_(params) {}
  void begin(std::uint32_t iteration) noexcept;
  void add(const MetricsSample& x) noexcept;
  IterationMetrics result() const noexcept;

 private:
  MetricsParams p_;
  IterationMetrics m_;
  double abs_s0_ = 0.0;
  double sum_e1_sq_ = 0.0;
  double sum_u_sq_ = 0.0;
};

}  // namespace pam::math
