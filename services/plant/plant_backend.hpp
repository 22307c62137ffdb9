// What the plant service drives: the simulated PAM joint or the hardware gateway (Modbus TCP).
// The controller cannot tell which one is behind this interface.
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
  // Connects to the rig and checks it; throws std::runtime_error with a message for the operator.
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
  // (README "Running on a real rig"). The simulation integrates in apply() and ignores output().
  virtual bool outputs_on_arrival() const noexcept { return false; }
  virtual void output(double /*u_l*/, double /*u_r*/) noexcept {}
  // True when x2 is estimated from the angle (the state topic says so: STATE_X2_ESTIMATED).
  virtual bool estimates_velocity() const noexcept { return false; }
  virtual math::PlantState state() const noexcept = 0;
  // Apply the valve voltages for one period (zero-order hold).
  virtual void apply(double u_l, double u_r, double period, std::uint64_t sample) noexcept = 0;
  // The safe output: both valves at the preload (u = 0 in (1)) or, for a gateway so configured, vented.
  virtual void safe_output() noexcept = 0;
  // False when the measurement is not valid (not finite, or beyond the configured limits).
  virtual bool state_ok() const noexcept = 0;
};

class SimBackend final : public PlantBackend {
 public:
  explicit SimBackend(const math::PlantParams& p) : plant_(p) {}
  const char* name() const noexcept override { return "sim"; }
  void reset(std::uint64_t seed, std::uint32_t iteration) override { plant_.reset(seed, iteration); }
  math::PlantState state() const noexcept override { return plant_.state(); }
  void apply(double u_l, double u_r, double period, std::uint64_t sample) noexcept override {
    plant_.step(u_l, u_r, period, sample);
  }
  void safe_output() noexcept override {}  // the simulation simply stops integrating
  bool state_ok() const noexcept override { return plant_.state_ok(); }

 private:
  math::PamPlant plant_;
};

std::unique_ptr<PlantBackend> make_backend(const config::Experiment& e);

}  // namespace pam::services
