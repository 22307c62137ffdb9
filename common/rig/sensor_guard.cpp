#include "rig/sensor_guard.hpp"

#include <cmath>
#include <cstdio>

namespace pam::rig {

const char* sensor_fault_name(SensorFault f) noexcept {
  switch (f) {
    case SensorFault::None: return "none";
    case SensorFault::NotFinite: return "not finite";
    case SensorFault::OutOfRange: return "out of range";
    case SensorFault::Jump: return "jump";
    case SensorFault::Stuck: return "stuck";
    case SensorFault::Stale: return "stale";
  }
  return "?";
}

void SensorGuard::reset(double now) noexcept {
  have_last_ = false;
  last_seq_ = -1;
  fresh_at_ = now;
  changed_at_ = now;
}

void SensorGuard::arm_stuck(double now) noexcept { changed_at_ = now; }

SensorFault SensorGuard::fail(SensorFault f, std::string why) {
  what_ = std::string("sensor fault (") + sensor_fault_name(f) + "): " + why;
  return f;
}

namespace {
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}
}  // namespace

SensorFault SensorGuard::check(const Reading& r, double now, bool running) noexcept {
  if (r.ok) {
    const bool fresh = r.sequence < 0 || last_seq_ < 0 || r.sequence != last_seq_;
    if (fresh) fresh_at_ = now;
    last_seq_ = r.sequence;
  }
  if (now - fresh_at_ > g_.stale_time)
    return fail(SensorFault::Stale, "no fresh reading for " + num(now - fresh_at_) + " s (gateway.stale_time " +
                                        num(g_.stale_time) + " s)");
  if (!r.ok) return SensorFault::None;  // one failed read is tolerated up to stale_time
  if (!std::isfinite(r.angle))
    return fail(SensorFault::NotFinite, "the module reports no valid angle (NaN or its error code)");
  if (r.angle < g_.angle_min || r.angle > g_.angle_max)
    return fail(SensorFault::OutOfRange, "angle " + num(r.angle) +
                                             " rad outside [gateway.angle_min, gateway.angle_max] = [" +
                                             num(g_.angle_min) + ", " + num(g_.angle_max) + "]");
  if (have_last_ && std::abs(r.angle - last_angle_) > g_.max_jump)
    return fail(SensorFault::Jump, "angle jumped " + num(r.angle - last_angle_) +
                                       " rad in one reading (gateway.max_jump " + num(g_.max_jump) + ")");
  if (!have_last_ || r.raw != last_raw_) changed_at_ = now;
  have_last_ = true;
  last_angle_ = r.angle;
  last_raw_ = r.raw;
  if (running && g_.stuck_time > 0.0 && now - changed_at_ > g_.stuck_time)
    return fail(SensorFault::Stuck, "angle reading unchanged for " + num(now - changed_at_) +
                                        " s while running (gateway.stuck_time " + num(g_.stuck_time) + " s)");
  return SensorFault::None;
}

}  // namespace pam::rig
