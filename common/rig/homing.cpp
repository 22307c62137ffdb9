#include "rig/homing.hpp"

#include <cmath>

#include "math/saturation.hpp"

namespace pam::rig {

void Homing::start(double now) noexcept {
  started_ = now;
  in_region_since_ = -1.0;
  integral_ = 0.0;
  state_ = HomingState::Moving;
}

double Homing::step(double now, double x1, double x2, double period) noexcept {
  if (state_ == HomingState::Failed) return 0.0;
  const double e = target_ - x1;
  if (g_.homing_ki > 0.0) {
    const double lim = g_.homing_u_max / g_.homing_ki;  // anti-windup: the integral alone never exceeds u_max
    integral_ = math::sat(integral_ + e * period, -lim, lim);
  }
  const double u =
      math::sat(g_.homing_kp * e + g_.homing_ki * integral_ - g_.homing_kd * x2, -g_.homing_u_max, g_.homing_u_max);
  const bool in_region = std::abs(e) <= g_.homing_tolerance && std::abs(x2) <= g_.homing_velocity_tolerance;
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
