#include "rig/gateway.hpp"

#include <cmath>
#include <cstdio>

#include "math/saturation.hpp"
#include "rig/register_codec.hpp"

namespace pam::rig {

Gateway::Gateway(const GatewaySetup& s, std::unique_ptr<IoDriver> io, std::function<double()> clock)
    : s_(s),
      io_(std::move(io)),
      clock_(std::move(clock)),
      est_(s.gateway.velocity_omega, s.period),
      guard_(s.gateway),
      homing_(s.gateway, s.x1_0, s.pam),
      safety_(module_safety(s.gateway, s.pam.u_o)),
      safe_(rig::safe_volts(s.gateway, s.pam.u_o)) {}

Gateway::~Gateway() {
  if (opened_) {
    safe_output();
    io_->close();
  }
}

void Gateway::open(double now) {
  io_->open(safety_);
  opened_ = true;
  safe_output();
  const Reading r = io_->read_sensor();
  if (!r.ok)
    throw RigError("gateway: " + io_->describe() + ": the first angle reading failed: " + io_->health().last_error);
  const auto& g = s_.gateway;
  if (!std::isfinite(r.angle) || r.angle < g.angle_min || r.angle > g.angle_max) {
    char b[512];
    std::snprintf(b, sizeof b,
                  "the angle reads %.4g rad (raw 0x%08x), outside [gateway.angle_min, gateway.angle_max] = [%g, %g]; "
                  "check gateway.angle_encoding, gateway.angle_radians_per_count, gateway.angle_offset and "
                  "gateway.angle_direction (common/rig/README.md: Calibrating the sensor)",
                  r.angle, r.raw, g.angle_min, g.angle_max);
    throw RigError("gateway: " + io_->describe() + ": " + b);
  }
  angle_ = r.angle;
  est_.reset(r.angle);
  good_ = est_.estimate();
  predicted_ = false;
  last_read_ = now;
  guard_.reset(now);
  guard_.check(r, now, false);
  last_write_ok_ = now;
}

void Gateway::trip(const std::string& why) {
  safe_output();
  if (!fault_) {
    fault_ = why;
    ++counters_.faults;
  }
}

bool Gateway::read(double now, bool running) {
  const Reading r = io_->read_sensor();
  if (clock_) now = clock_();
  const SensorFault f = guard_.check(r, now, running);
  if (f != SensorFault::None) {
    trip(guard_.what());
    return false;
  }
  // The estimator is told when the reading was taken: a late tick of a loaded machine would
  // otherwise look like a velocity spike (seen: |s_phi| 4.5 after a 10 ms stall at 5 ms).
  double dt = now - last_read_;
  last_read_ = now;
  // With a sequence counter of known period, the time between two readings is the module's, not
  // the gateway's: a reply that waited in a queue is not a sample taken late (seen: |s_phi| 0.51
  // from such a reading on a loaded machine).
  bool by_counter = false;
  if (r.ok && r.sequence >= 0 && s_.gateway.sequence_period > 0.0) {
    if (last_seq_ >= 0) {
      dt = static_cast<double>((r.sequence - last_seq_ + 65536) % 65536) * s_.gateway.sequence_period;
      by_counter = true;
    }
    last_seq_ = r.sequence;
  }
  if (r.ok) {
    angle_ = r.angle;
    // Timed by the counter, dt runs from the last good reading: the predictions made since for the
    // failed ones covered part of it already and are undone first. Counted twice, 20 ms without an
    // answer moved the estimate by about half the velocity, and the valves got 0 and 8.2 V.
    if (by_counter && predicted_) est_.rewind(good_);
    est_.update(r.angle, dt);
    good_ = est_.estimate();
    predicted_ = false;
  } else {
    est_.update(std::nan(""), dt);  // prediction only until the next good reading
    predicted_ = true;
  }
  return true;
}

bool Gateway::write(double u_l, double u_r, double now) {
  const math::ValveVoltages v = math::clamp_valves(u_l, u_r, s_.valves, safe_);
  if (v.clipped) ++counters_.clamped;
  const double ls = v.u_l, rs = v.u_r;
  ++counters_.writes;
  if (io_->write_valves(volts_to_counts(ls, s_.gateway), volts_to_counts(rs, s_.gateway))) {
    last_write_ok_ = now;
    return true;
  }
  if (now - last_write_ok_ > s_.gateway.stale_time) {
    trip("output fault: the valve setpoints could not be written for " + std::to_string(now - last_write_ok_) + " s (" +
         io_->health().last_error + ")");
    return false;
  }
  return true;
}

void Gateway::start_homing(double now) {
  est_.reset(angle_);
  good_ = est_.estimate();
  predicted_ = false;
  last_read_ = now;
  homing_.start(now);
}

HomingState Gateway::home(double now) {
  if (fault_) return HomingState::Failed;
  if (!read(now, false)) return HomingState::Failed;
  const math::PlantState x = state();
  const double u = homing_.step(now, x.x1, x.x2, s_.period);
  if (homing_.state() == HomingState::Failed) {
    char b[160];
    std::snprintf(b, sizeof b, "homing failed: not within %g rad of %g rad at rest after %g s (angle %.4g rad)",
                  s_.gateway.homing_tolerance, homing_.target(), s_.gateway.homing_timeout, x.x1);
    trip(b);
    return HomingState::Failed;
  }
  // (1): u_l = u_o + alpha_u u, u_r = u_o - alpha_u u.
  const math::ValveVoltages vv = math::valve_map(u, s_.pam, s_.valves);
  if (!write(vv.u_l, vv.u_r, now)) return HomingState::Failed;
  return homing_.state();
}

void Gateway::begin_run(double now) { guard_.arm_stuck(now); }

bool Gateway::apply(double u_l, double u_r, double now) { return output(u_l, u_r, now) && measure(now); }

bool Gateway::output(double u_l, double u_r, double now) { return !fault_ && write(u_l, u_r, now); }

bool Gateway::measure(double now) { return !fault_ && read(now, true); }

void Gateway::keep_alive(double now) {
  safe_output();
  if (!fault_) read(now, false);
}

bool Gateway::safe_output() noexcept {
  ++counters_.safe_writes;
  const std::uint16_t c = volts_to_counts(safe_, s_.gateway);
  return io_->write_valves(c, c);
}

void Gateway::clear_fault(double now) {
  fault_.reset();
  guard_.reset(now);
  last_write_ok_ = now;
}

}  // namespace pam::rig
