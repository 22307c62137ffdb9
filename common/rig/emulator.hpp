// The rig emulator's core, apart from sockets: the PAM joint of common/math integrated in real time
// at a fine internal step whatever the polling rate, two valves (optionally with a first-order
// lag), an angle sensor that updates at its own rate, quantised to whole counts with noise, a
// register bank with the gateway's register map, the I/O module's own communication watchdog,
// injected faults, and a record of every setpoint the valves received. The caller gives the time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "config/specs.hpp"
#include "math/pam_plant.hpp"

namespace pam::config {
struct Experiment;
}

namespace pam::rig {

enum class EmuFault : int {
  None = 0,
  Stuck = 1,       // the angle registers freeze, the sequence counter goes on (a broken sensor)
  Dropout = 2,     // requests get no reply (the server ignores them)
  Delay = 3,       // replies come `arg` ms late
  Disconnect = 4,  // the connection is closed and refused for `arg` ms
  Jump = 5,        // the angle reads `arg` mrad off (default 500)
  OutOfRange = 6,  // the angle reads beyond gateway.angle_max
  Nan = 7,         // the module reports "no valid value" (NaN / its error code)
  Stale = 8,       // the whole input image freezes, sequence counter included
};
const char* emu_fault_name(EmuFault f) noexcept;
EmuFault emu_fault_from_name(const std::string& name);  // throws std::invalid_argument

struct EmulatorOptions {
  double step = 1e-4;           // [s] internal integration step (RK4)
  double sensor_period = 2e-4;  // [s] the sensor's update period (sequence counter + 1): a 5 kHz module
  double noise = 0.0001;        // [rad] uniform sensor noise amplitude (+-), before quantisation
  double valve_lag = 0.0;       // [s] first-order lag of each valve's pressure; 0 = none
  // The module's own watchdog as it leaves the factory: no write this long -> outputs to the safe
  // values [s]; 0 = none (the last setpoints stay, as on a real module nobody configured). The
  // gateway sets it through gateway.module_watchdog_register (counts of gateway.module_watchdog_unit)
  // and the safe values through gateway.safe_l/r_register (factory: 0 counts); with those at -1 the
  // safe values are gateway.safe_output's (set with the module's own tool).
  double watchdog = 0.0;
  bool refuse_watchdog = false;  // writes to those registers get a Modbus exception (a module without them)
  double x1_start = 0.0;         // [rad] the joint at rest here at start
  double end_stop = 2.5;         // [rad] mechanical end stops at +-this
  int control_register = 100;    // holding registers: fault code, fault argument
  double wall_offset = 0.0;      // added to the time in the record (wall clock of time 0)
};

struct ValveRecord {
  double t = 0.0;  // wall-clock time [s]
  std::uint16_t left = 0, right = 0;
  double u_l = 0.0, u_r = 0.0;  // [V]
  bool by_watchdog = false;     // the module's own watchdog applied the safe values
  bool in_range = true;         // both within [valves.v_min, valves.v_max]
};

// What the emulated rig takes of an experiment: the module's register map (gateway.*), the joint's
// model (plant.*, valves.*), the period and the seed of the disturbance and sensor noise.
// emulator_setup() picks them from a validated experiment.
struct EmulatorSetup {
  config::GatewaySpec gateway;
  math::PlantParams plant;
  double period = 0.005;   // trial.period [s]: the disturbance's period index
  std::uint64_t seed = 1;  // trial.seed
};
EmulatorSetup emulator_setup(const config::Experiment& e);

class EmulatorCore {
 public:
  EmulatorCore(const EmulatorSetup& s, EmulatorOptions o);

  int holding_count() const noexcept { return static_cast<int>(holding_.size()); }
  int input_count() const noexcept { return static_cast<int>(input_.size()); }

  // Integrates the joint up to time `now` [s since start], updates the sensor and the watchdog.
  void advance(double now);
  // Modbus function 16/6 on holding registers [addr, addr + n). False: illegal data address.
  bool write_holding(int addr, const std::uint16_t* v, int n, double now);
  bool read_holding(int addr, std::uint16_t* out, int n) const;
  // Modbus function 4 on input registers. False: illegal data address.
  bool read_input(int addr, std::uint16_t* out, int n) const;

  void set_fault(EmuFault f, double arg, double now);
  EmuFault fault() const noexcept { return fault_; }
  double fault_arg() const noexcept { return fault_arg_; }

  const math::PlantState& state() const noexcept { return x_; }
  double u_l() const noexcept { return cmd_l_; }
  double u_r() const noexcept { return cmd_r_; }
  bool outputs_safe() const noexcept { return safe_; }
  double watchdog_time() const noexcept;  // [s] in force: the register's, or the factory setting
  std::uint64_t watchdog_trips() const noexcept { return trips_; }
  std::uint64_t out_of_range_writes() const noexcept { return out_of_range_; }
  const std::vector<ValveRecord>& record() const noexcept { return record_; }
  // The wall clock of time 0, read by the server beside its own time 0 (the records' t).
  void set_wall_offset(double wall) noexcept { o_.wall_offset = wall; }
  // Removes and returns the records so far (the server appends them to its file).
  std::vector<ValveRecord> take_record();
  // Events in words (watchdog, faults), taken by the server for its log.
  std::vector<std::string> take_events();

 private:
  void sample_sensor(std::uint64_t k);
  void apply_outputs(double now, bool by_watchdog);
  std::uint16_t safe_counts(int reg) const noexcept;
  bool safety_register(int addr) const noexcept;
  EmulatorSetup s_;
  EmulatorOptions o_;
  math::PlantState x_;
  double t_ = 0.0;  // model time
  std::uint64_t steps_ = 0;
  double cmd_l_, cmd_r_;  // valve setpoints in force [V]
  double p_l_, p_r_;      // the valves' effective voltages (after the lag)
  double last_write_ = 0.0;
  bool safe_ = true;  // until the first write, the outputs are at the safe values
  std::uint64_t trips_ = 0, out_of_range_ = 0;
  std::uint64_t sensor_k_ = 0;
  std::uint16_t sequence_ = 0;
  EmuFault fault_ = EmuFault::None;
  double fault_arg_ = 0.0;
  std::vector<std::uint16_t> holding_, input_;
  std::vector<ValveRecord> record_;
  std::vector<std::string> events_;
};

}  // namespace pam::rig
