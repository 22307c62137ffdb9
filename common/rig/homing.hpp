// Homing between iterations: a bounded PID on the measured angle brings the joint to the start
// region (plant.initial_state.x1, at rest), holds it there for gateway.homing.hold, then reports
// ready. The PID follows a reference that moves from where the joint is to the start angle at
// gateway.homing.speed (0: a step to it), so that a joint lying at an end stop after a fault is not
// swung across the range (a step from -2.5 rad overshot 0.7 rad by 1.97 rad, into the other stop). Not exact on
// purpose: the start state of each iteration differs a little, which is the situation the paper's time-varying boundary
// layer (13) is made for. Pure: the caller gives time.
#pragma once

#include "config/specs.hpp"

namespace pam::rig {

enum class HomingState { Moving, Ready, Failed };

class Homing {
 public:
  Homing(const config::GatewaySpec& g, double target_x1) : g_(g), target_(target_x1) {}
  void start(double now) noexcept;
  // One period with the measured angle and the estimated velocity; returns the input u of (1).
  double step(double now, double x1, double x2, double period) noexcept;
  HomingState state() const noexcept { return state_; }
  double target() const noexcept { return target_; }
  // Where the reference is now (the start angle once it got there).
  double reference() const noexcept { return reference_; }

 private:
  config::GatewaySpec g_;
  double target_;
  double started_ = 0.0;
  double in_region_since_ = -1.0;
  double integral_ = 0.0;  // of the error [rad s], clamped so that ki * integral stays within u_max
  double reference_ = 0.0;
  bool reference_set_ = false;  // set from the first finite reading after start()
  HomingState state_ = HomingState::Moving;
};

}  // namespace pam::rig
