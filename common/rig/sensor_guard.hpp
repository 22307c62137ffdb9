// Sensor-fault detection for a rig that measures the angle only: not finite (or the module's
// "no valid value" code), out of the valid range, a jump no joint can make in one sample, a
// reading stuck while the joint should move, and stale data (reads failing, or the module's
// sequence counter standing still). Pure: the caller gives the time. common/rig/README.md.
#pragma once

#include <cstdint>
#include <string>

#include "config/specs.hpp"

namespace pam::rig {

enum class SensorFault { None, NotFinite, OutOfRange, Jump, Stuck, Stale };
const char* sensor_fault_name(SensorFault f) noexcept;

struct Reading {
  bool ok = false;        // the read succeeded
  double angle = 0.0;     // [rad]
  std::uint32_t raw = 0;  // register bits
  int sequence = -1;      // the module's sequence counter, -1 = none
};

class SensorGuard {
 public:
  explicit SensorGuard(const config::GatewaySpec& g) : g_(g) {}
  // Forget the history (start of a session, or after an operator cleared a fault).
  void reset(double now) noexcept;
  // Start of an iteration: the stuck timer counts from now (a joint at rest in homing is not stuck).
  void arm_stuck(double now) noexcept;
  // One read attempt. `running`: an iteration is running (the stuck check applies).
  SensorFault check(const Reading& r, double now, bool running) noexcept;
  // The last fault in words (names the value and the limit).
  const std::string& what() const noexcept { return what_; }

 private:
  SensorFault fail(SensorFault f, std::string why);
  config::GatewaySpec g_;
  bool have_last_ = false;
  double last_angle_ = 0.0;
  std::uint32_t last_raw_ = 0;
  int last_seq_ = -1;
  double fresh_at_ = 0.0;    // last reading that was new
  double changed_at_ = 0.0;  // last change of the raw value
  std::string what_;
};

}  // namespace pam::rig
