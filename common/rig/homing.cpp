#include "rig/homing.hpp"

#include <algorithm>
#include <cmath>

#include "math/saturation.hpp"

namespace pam::rig {

Homing::Homing(const config::GatewaySpec& g, double target_x1, const math::PamParams& model)
    : g_(g), target_(target_x1), model_(math::derive_constants(model)), u_o_(model.u_o) {}

void Homing::start(double now) noexcept {
  started_ = now;
  in_region_since_ = -1.0;
  integral_ = 0.0;
  reference_set_ = false;
  reference_velocity_ = 0.0;
  feedforward_ = 0.0;
  state_ = HomingState::Moving;
}

double Homing::step(double now, double x1, double x2, double period) noexcept {
  if (state_ == HomingState::Failed) return 0.0;
  // The reference: from the first reading towards the target at up to gateway.homing.speed; with
  // gateway.homing.acceleration a its speed changes by at most a * period a step and is at most the
  // speed from which slowing down by a * period a step stops within the distance d left
  // (v^2 / (2 a) + v period / 2 <= d), so that it arrives at rest.
  if (!reference_set_) {
    reference_ = std::isfinite(x1) ? x1 : target_;
    reference_set_ = true;
  }
  double reference_acceleration = 0.0;
  if (g_.homing_speed > 0.0 && period > 0.0) {
    const double left = target_ - reference_;
    double speed = g_.homing_speed;
    const double a = g_.homing_acceleration;
    if (a > 0.0) {
      const double half = 0.5 * a * period;
      speed = std::min({speed, std::abs(reference_velocity_) + a * period,
                        std::sqrt(2.0 * a * std::abs(left) + half * half) - half});
    }
    double v = 0.0;
    if (speed * period >= std::abs(left)) {
      reference_ = target_;  // there (within one step): at rest
    } else {
      v = left > 0.0 ? speed : -speed;
      reference_ += v * period;
    }
    // (without an acceleration bound the reference's speed jumps: no acceleration to feed forward)
    if (a > 0.0) reference_acceleration = (v - reference_velocity_) / period;
    reference_velocity_ = v;
  } else {
    reference_ = target_;
    reference_velocity_ = 0.0;
  }
  // (6) solved for u along the reference: x2' = u_o h1 x1 + h2 x2 + (g1 + g2 x1^2) u (+ d_s, unknown).
  feedforward_ = 0.0;
  if (g_.homing_feedforward) {
    const double gain = model_.g1 + model_.g2 * reference_ * reference_;
    const double ff = (reference_acceleration - u_o_ * model_.h1 * reference_ - model_.h2 * reference_velocity_) / gain;
    if (gain > 0.0 && std::isfinite(ff)) feedforward_ = ff;
  }
  const double e = reference_ - x1;
  if (g_.homing_ki > 0.0) {
    const double lim = g_.homing_u_max / g_.homing_ki;  // anti-windup: the integral alone never exceeds u_max
    integral_ = math::sat(integral_ + e * period, -lim, lim);
  }
  const double u =
      math::sat(feedforward_ + g_.homing_kp * e + g_.homing_ki * integral_ + g_.homing_kd * (reference_velocity_ - x2),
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
