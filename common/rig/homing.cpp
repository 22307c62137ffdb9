#include "rig/homing.hpp"

#include <cmath>

#include "math/saturation.hpp"

namespace pam::rig {

void Homing::start(double now) noexcept {
  started_ = now;
  in_region_since_ = -1.0;
  integral_ = 0.0;
  reference_set_ = false;
  state_ = HomingState::Moving;
}

double Homing::step(double now, double x1, double x2, double period) noexcept {
  if (state_ == HomingState::Failed) return 0.0;
  // The reference: from the first reading towards the target at gateway.homing.speed.
  if (!reference_set_) {
    reference_ = std::isfinite(x1) ? x1 : target_;
    reference_set_ = true;
  }
  double reference_velocity = 0.0;
  if (g_.homing_speed > 0.0 && period > 0.0) {
    const double max_step = g_.homing_speed * period;
    const double d = math::sat(target_ - reference_, -max_step, max_step);
    reference_ += d;
    reference_velocity = d / period;
  } else {
    reference_ = target_;
  }
  const double e = reference_ - x1;
  if (g_.homing_ki > 0.0) {
    const double lim = g_.homing_u_max / g_.homing_ki;  // anti-windup: the integral alone never exceeds u_max
    integral_ = math::sat(integral_ + e * period, -lim, lim);
  }
  const double u = math::sat(g_.homing_kp * e + g_.homing_ki * integral_ + g_.homing_kd * (reference_velocity - x2),
                             -g_.homing_u_max, g_.homing_u_max);
  const bool in_region = std::abs(target_ - x1) <= g_.homing_tolerance && std::abs(x2) <= g_.homing_velocity_tolerance;
  if (!in_region) {
    in_region_since_ = -1.0;
  } else if (in_region_since_ < 0.0) {
    in_region_since_ = now;
  }
  if (in_region && now - in_region_since_ >= g_.homing_hold) {
    state_ = HomingState::Ready;
  } else if (now - started_ > g_.homing_timeout) {
    state_ = HomingState::Failed;
    return 0.0;
  } else if (state_ == HomingState::Ready) {
    state_ = HomingState::Moving;  // drifted out while waiting for the start
  }
  return u;
}

}  // namespace pam::rig
