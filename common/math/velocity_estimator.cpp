#include "math/velocity_estimator.hpp"

#include <cmath>
#include <stdexcept>

namespace pam::math {

AlphaBetaEstimator::AlphaBetaEstimator(double omega, double period) : omega_(omega), period_(period) {
  if (!(omega > 0.0) || !std::isfinite(omega)) throw std::invalid_argument("velocity estimator: omega must be > 0");
  if (!(period > 0.0) || !std::isfinite(period)) throw std::invalid_argument("velocity estimator: period must be > 0");
  // Critically damped alpha-beta: both closed-loop poles at theta = exp(-omega Ts).
  const double theta = std::exp(-omega * period);
  alpha_ = 1.0 - theta * theta;
  beta_ = (1.0 - theta) * (1.0 - theta);
}

void AlphaBetaEstimator::reset(double x1) noexcept {
  est_.x1 = x1;
  est_.x2 = 0.0;
}

const VelocityEstimate& AlphaBetaEstimator::update(double z) noexcept { return update(z, period_); }

const VelocityEstimate& AlphaBetaEstimator::update(double z, double dt) noexcept {
  if (!(dt > 0.0) || !std::isfinite(dt)) return est_;  // two readings at the same instant: nothing new
  // The same filter for a sample that came after dt instead of the nominal period (a late or an
  // early tick of a soft real-time loop): the gains for theta = exp(-omega dt).
  double a = alpha_, b = beta_;
  if (dt != period_) {
    const double theta = std::exp(-omega_ * dt);
    a = 1.0 - theta * theta;
    b = (1.0 - theta) * (1.0 - theta);
  }
  const double predicted = est_.x1 + dt * est_.x2;
  if (!std::isfinite(z)) {
    est_.x1 = predicted;
    ++skipped_;
    return est_;
  }
  const double residual = z - predicted;
  est_.x1 = predicted + a * residual;
  est_.x2 += b / dt * residual;
  return est_;
}

}  // namespace pam::math
