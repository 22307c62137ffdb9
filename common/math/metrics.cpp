#include "math/metrics.hpp"

#include <cmath>

namespace pam::math {

void MetricsAccumulator::begin(std::uint32_t iteration) noexcept {
  m_ = IterationMetrics{};
  m_.iteration = iteration;
  abs_s0_ = sum_e1_sq_ = sum_u_sq_ = 0.0;
}

void MetricsAccumulator::add(const MetricsSample& x) noexcept {
  if (m_.samples == 0) abs_s0_ = std::abs(x.s);
  ++m_.samples;
  if (x.fault) ++m_.fault_samples;
  if (x.valve_clipped) ++m_.valve_clipped_samples;
  const double layer = std::abs(x.s_layer);
  // NaN compares false: a non-finite value must count as a violation, not vanish.
  if (!(layer <= m_.J)) m_.J = std::isnan(layer) ? INFINITY : layer;
  if (!(std::abs(x.s) < abs_s0_ * std::exp(-p_.mu * x.t) + p_.b_s)) m_.theorem_bound_ok = false;
  const double ae1 = std::abs(x.e1);
  if (!(ae1 <= m_.max_abs_e1)) m_.max_abs_e1 = std::isnan(ae1) ? INFINITY : ae1;
  if (x.t >= p_.settle_time && !(ae1 <= m_.max_abs_e1_after_settle))
    m_.max_abs_e1_after_settle = std::isnan(ae1) ? INFINITY : ae1;
  const double au = std::abs(x.u);
  if (!(au <= m_.max_abs_u)) m_.max_abs_u = std::isnan(au) ? INFINITY : au;
  sum_e1_sq_ += x.e1 * x.e1;
  sum_u_sq_ += x.u * x.u;
}

IterationMetrics MetricsAccumulator::result() const noexcept {
  IterationMetrics r = m_;
  r.constraint_ok = r.J < p_.b_s;
  if (r.samples > 0) {
    r.rms_e1 = std::sqrt(sum_e1_sq_ / static_cast<double>(r.samples));
    r.rms_u = std::sqrt(sum_u_sq_ / static_cast<double>(r.samples));
  }
  return r;
}

}  // namespace pam::math
