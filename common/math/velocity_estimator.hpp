// Angular velocity from angle measurements alone, for a rig whose sensor gives the angle only
// (the hardware gateway). An alpha-beta filter, tuned as the critically damped ("fading memory")
// case: it is the steady-state Kalman filter of a constant-velocity model, has one tuning knob
// (the bandwidth omega: a double closed-loop pole at exp(-omega Ts)), tracks a ramp with no lag
// and a constant acceleration a with a position error of about a / omega^2, and costs a handful
// of flops a sample. Pure, allocation-free.
#pragma once

namespace pam::math {

struct VelocityEstimate {
  double x1 = 0.0;  // filtered angle [rad]
  double x2 = 0.0;  // estimated angular velocity [rad/s]
};

class AlphaBetaEstimator {
 public:
  // omega: bandwidth [rad/s] (> 0), period: sample time [s] (> 0). Throws std::invalid_argument.
  AlphaBetaEstimator(double omega, double period);

  // Starts from angle x1 at rest.
  void reset(double x1) noexcept;
  // One measurement. A non-finite measurement is skipped (prediction only) and counted.
  const VelocityEstimate& update(double measured_x1) noexcept;
  // One measurement taken dt after the previous one (the gains for that interval); dt <= 0 is
  // ignored. update(z) is update(z, period).
  const VelocityEstimate& update(double measured_x1, double dt) noexcept;

  // Back to an earlier estimate (the caller's copy of it), the counts kept: for a caller that
  // predicted through failed readings and then gets one timed from the last good reading.
  void rewind(const VelocityEstimate& earlier) noexcept { est_ = earlier; }

  const VelocityEstimate& estimate() const noexcept { return est_; }
  double alpha() const noexcept { return alpha_; }
  double beta() const noexcept { return beta_; }
  unsigned long skipped() const noexcept { return skipped_; }

 private:
  double omega_;
  double period_;
  double alpha_;
  double beta_;
  VelocityEstimate est_;
  unsigned long skipped_ = 0;
};

}  // namespace pam::math
