// The hardware gateway, apart from DDS: drives the rig's two valves and reads its angle sensor
// through an IoDriver, estimates the velocity (alpha-beta, common/math/velocity_estimator.hpp),
// watches the sensor (sensor_guard.hpp), homes the joint between iterations (homing.hpp), and
// applies the configured safe output on a fault, on request and when destroyed. A fault is
// latched until clear_fault(). pam-plant wraps it as its "gateway" backend.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config/specs.hpp"
#include "math/pam_plant.hpp"
#include "math/velocity_estimator.hpp"
#include "rig/homing.hpp"
#include "rig/io_driver.hpp"
#include "rig/module_safety.hpp"
#include "rig/sensor_guard.hpp"

namespace pam::config {
struct Experiment;
}

namespace pam::rig {

// What the gateway takes of an experiment: its own settings (gateway.*), the period, the homing's
// target and the valve map (1) with its limits. gateway_setup() picks them from a validated experiment.
struct GatewaySetup {
  config::GatewaySpec gateway;
  double period = 0.005;     // trial.period [s]: the velocity estimator's and the homing PID's step
  double x1_0 = 0.0;         // plant.initial_state.x1 [rad]: where homing brings the joint
  math::PamParams pam;       // valves.u_o and the muscles' map of u to the two valves (1)
  math::ValveLimits valves;  // valves.v_min, valves.v_max
};
GatewaySetup gateway_setup(const config::Experiment& e);

struct GatewayCounters {
  std::uint64_t writes = 0;
  std::uint64_t clamped = 0;  // setpoints clamped to [valves.v_min, valves.v_max] before leaving
  std::uint64_t faults = 0;
  std::uint64_t safe_writes = 0;
};

class Gateway {
 public:
  // clock (optional): seconds, the same clock as the `now` arguments; a reading is then stamped
  // with the time its reply came, not the time it was asked for (a late reply is a late sample).
  Gateway(const GatewaySetup& s, std::unique_ptr<IoDriver> io, std::function<double()> clock = {});
  ~Gateway();  // the safe output, best effort

  // Connects, checks the register map, sets the module's watchdog and safe values and reads them back
  // (module_safety.hpp), checks the first reading, writes the safe output. Throws RigError.
  void open(double now);
  // What the configuration leaves unchecked (no module watchdog, safe values set with the module's tool).
  const std::vector<std::string>& warnings() const noexcept { return safety_.warnings; }
  // What open() wrote to the module and read back.
  const ModuleSafety& module_settings() const noexcept { return safety_; }
  // Starts bringing the joint to the start region.
  void start_homing(double now);
  // One homing period: read, estimate, check, the homing law, write.
  HomingState home(double now);
  // The iteration begins (the stuck check counts from now).
  void begin_run(double now);
  // One running period: the setpoints go out (clamped), then the angle is read. False on a fault.
  bool apply(double u_l, double u_r, double now);
  // The two halves of apply(): setpoints out now (when a command arrives), the angle read at the tick.
  bool output(double u_l, double u_r, double now);
  bool measure(double now);
  // Between iterations: the safe output again (so the module's watchdog stays quiet) and a read.
  void keep_alive(double now);
  // Both valves to the safe output (vent: 0 V; preload: u_o). Never throws; false if the write failed
  // (the module's own watchdog then applies the same safe values).
  bool safe_output() noexcept;

  math::PlantState state() const noexcept { return {angle_, est_.estimate().x2}; }
  bool faulted() const noexcept { return fault_.has_value(); }
  const std::string& fault() const noexcept { return fault_ ? *fault_ : none_; }
  void clear_fault(double now);
  const GatewayCounters& counters() const noexcept { return counters_; }
  const IoDriver& io() const noexcept { return *io_; }
  double safe_volts() const noexcept { return safe_; }

 private:
  bool read(double now, bool running);
  bool write(double u_l, double u_r, double now);
  void trip(const std::string& why);
  GatewaySetup s_;
  std::unique_ptr<IoDriver> io_;
  std::function<double()> clock_;
  math::AlphaBetaEstimator est_;
  SensorGuard guard_;
  Homing homing_;
  ModuleSafety safety_;
  double safe_;
  double angle_ = 0.0;
  double last_read_ = 0.0;  // when the last reading was taken
  int last_seq_ = -1;       // its sequence counter
  // The estimate at the last good reading, and whether failed readings have been predicted since
  // (a reading timed by the counter spans them: their prediction is undone before it counts).
  math::VelocityEstimate good_;
  bool predicted_ = false;
  double last_write_ok_ = 0.0;
  std::optional<std::string> fault_;
  std::string none_;
  GatewayCounters counters_;
  bool opened_ = false;
};

}  // namespace pam::rig
