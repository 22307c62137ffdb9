// What the plant service drives: the simulated PAM joint, the hardware gateway (Modbus TCP), ...
// The controller cannot tell which one is behind this interface.
//
// The lifecycle, in the terms of ros2_control's hardware interface (on_configure, on_activate,
// read, write, on_deactivate):
//   configure   the constructor, from the experiment: backend_registry.cpp makes the backend that
//               plant.backend names (allocate and check here; throw with a message naming the key)
//   activate    open(now): connect to the rig and check it
//   read        state(), state_ok(), rig_fault(): the measurement of the current sample
//   write       apply(): one period with the valve voltages (zero-order hold), and for real valves
//               output(): the setpoints as soon as the command arrives
//   deactivate  safe_output(): the safe output; also on every fault, the watchdog, ABORT, FINISH, a
//               stop and at the end of each iteration (one output, the same on every path)
// Between iterations: reset() and home() bring the joint to the start region, begin_run() starts
// the samples, idle() runs while no iteration does. PlantCore calls all of these (no DDS there).
//
// A new backend: its class in services/plant/<name>_backend.hpp (and a .cpp in CMakeLists.txt if it
// needs one), a line in backend_registry.cpp's table, its name in plant.backend's choices
// (common/config/keys_plant.cpp; a test keeps the two lists equal). services/README.md "Extending pam-ilc".
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "config/experiment.hpp"
#include "math/pam_plant.hpp"

namespace pam::services {

enum class HomeResult { Ready, Moving, Failed };

class PlantBackend {
 public:
  virtual ~PlantBackend() = default;
  virtual const char* name() const noexcept = 0;
  // activate: connects to the rig and checks it; throws std::runtime_error with a message for the operator.
  virtual void open(double /*now*/) {}
  // Start bringing the joint to the start region of iteration `iteration` (the simulation: the
  // initial state drawn from (seed, iteration), at once).
  virtual void reset(std::uint64_t seed, std::uint32_t iteration) = 0;
  // One period of homing (realtime); the simulation is ready at once.
  virtual HomeResult home(double /*now*/) { return HomeResult::Ready; }
  // The iteration's first sample follows.
  virtual void begin_run(double /*now*/) {}
  // Between iterations, at least every 50 ms (the gateway: the safe output again, so that the
  // I/O module's own watchdog stays quiet, and a reading for the state topic).
  virtual void idle(double /*now*/) noexcept {}
  // A latched fault of the rig (sensor, homing, I/O), or nullptr. Cleared only by clear_fault().
  virtual const std::string* rig_fault() const noexcept { return nullptr; }
  virtual void clear_fault(double /*now*/) {}
  // Real valves: the setpoints of the command answering the current state go out as soon as it
  // arrives (output()), and the next tick only reads the sensor (apply() then skips the write);
  // waiting for the tick would add a period of delay, which makes the learning drift
  // (common/rig/README.md). The simulation integrates in apply() and ignores output().
  virtual bool outputs_on_arrival() const noexcept { return false; }
  virtual void output(double /*u_l*/, double /*u_r*/) noexcept {}
  // True when x2 is estimated from the angle (the state topic says so: STATE_X2_ESTIMATED).
  virtual bool estimates_velocity() const noexcept { return false; }
  // read: the state of the current sample.
  virtual math::PlantState state() const noexcept = 0;
  // write: apply the valve voltages for one period (zero-order hold).
  virtual void apply(double u_l, double u_r, double period, std::uint64_t sample) noexcept = 0;
  // A period the plant skipped (realtime, a late wake-up): the rig went through it with the held
  // voltages. The simulations integrate it (apply); real I/O does nothing (the rig moved on its own,
  // the next apply() measures it), so a stall is never followed by a burst of exchanges.
  virtual void skip(double u_l, double u_r, double period, std::uint64_t sample) noexcept {
    apply(u_l, u_r, period, sample);
  }
  // deactivate: the one safe output of every stop path: both valves at the preload (u = 0 in (1)) or,
  // for the gateway, gateway.safe_output (vent: 0 V). False if it could not be written.
  virtual bool safe_output() noexcept = 0;
  // Real valves (the gateway): a latched fault and "the rig may be moving" are kept durably
  // (safety_record.hpp), so they outlive the process. The simulations keep them in memory only.
  virtual bool real_rig() const noexcept { return false; }
  // read: false when the measurement is not valid (not finite, or beyond the configured limits).
  virtual bool state_ok() const noexcept = 0;
};

}  // namespace pam::services
