// Homing between iterations: a bounded PID on the measured angle brings the joint to the start
// region (plant.initial_state.x1, at rest), holds it there for gateway.homing.hold, then reports
// ready. The PID follows a reference that moves from where the joint is to the start angle at up to
// gateway.homing.speed (0: a step to it), speeding up and slowing down at gateway.homing.acceleration
// so that it arrives at rest, so that a joint lying at an end stop after a fault is not swung across
// the range (a step from -2.5 rad overshot 0.7 rad by 1.97 rad, into the other stop). With
// gateway.homing.feedforward the input that model (6) needs for the reference's motion is added, and
// the PID only corrects what the model misses (the disturbance, a model unlike the rig): the joint
// follows the reference instead of lagging it and swinging past the start angle (0.13-0.18 rad past
// it with the PID alone, 2.5-5 s to be ready; tests/common/rig/gateway_test.cpp). Not exact on
// purpose: the start state of each iteration differs a little, which is the situation the paper's time-varying boundary
// layer (13) is made for. Pure: the caller gives time.
#pragma once

#include "config/specs.hpp"
#include "math/pam_plant.hpp"

namespace pam::rig {

enum class HomingState { Moving, Ready, Failed };

class Homing {
 public:
  // `model`: plant.pam.* (Table 1), the feedforward's model (6); used only with gateway.homing.feedforward.
  Homing(const config::GatewaySpec& g, double target_x1, const math::PamParams& model = {});
  void start(double now) noexcept;
  // One period with the measured angle and the estimated velocity; returns the input u of (1).
  double step(double now, double x1, double x2, double period) noexcept;
  HomingState state() const noexcept { return state_; }
  double target() const noexcept { return target_; }
  // Where the reference is now (the start angle once it got there).
  double reference() const noexcept { return reference_; }
  double reference_velocity() const noexcept { return reference_velocity_; }
  // The feedforward of the last step (0 without gateway.homing.feedforward).
  double feedforward() const noexcept { return feedforward_; }

 private:
  config::GatewaySpec g_;
  double target_;
  double started_ = 0.0;
  double in_region_since_ = -1.0;
  double integral_ = 0.0;  // of the error [rad s], clamped so that ki * integral stays within u_max
  double reference_ = 0.0;
  double reference_velocity_ = 0.0;  // [rad/s]
  double feedforward_ = 0.0;
  math::DerivedConstants model_;  // (6)'s h1, h2, g1, g2
  double u_o_ = 0.0;              // valves.u_o of (6)
  bool reference_set_ = false;    // set from the first finite reading after start()
  HomingState state_ = HomingState::Moving;
};

}  // namespace pam::rig
