// The settings of single components, as plain values: no math, no law (experiment.hpp gathers them
// into the one Experiment with the laws' and the plant model's parameters). A component that needs
// only its own settings includes this header: common/rig takes the GatewaySpec (gateway.*).
#pragma once

#include <string>

namespace pam::config {

struct ReferenceSpec {
  std::string kind = "cosine";  // cosine | csv
  double amplitude = 0.5;       // [rad]
  double period = 5.0;          // [s]; Section V: x1d = 0.5 cos(pi t / 2.5)
  double offset = 0.0;          // [rad]
  std::string file;             // csv: columns time, angle[, velocity[, acceleration]]
};

// How the plant service runs (pam-plant; pam-sim ignores it).
struct PlantServiceSpec {
  std::string backend = "sim";     // plant.backend: sim | gateway | sim_lag (services/plant/backend_registry.cpp)
  double valve_lag = 0.02;         // [s] plant.valve_lag: sim_lag's valve time constant
  std::string clock = "lockstep";  // lockstep | realtime
  double watchdog = 0.0;           // [s] no valid command for this long -> safe output; 0 = auto
  int realtime_priority = 0;       // SCHED_FIFO priority in realtime mode; 0 = normal scheduling
  std::string realtime_cpus;       // realtime: CPUs of plant and controller ("" none, "last", "1", "2,3")
  bool lock_memory = true;         // realtime: mlockall and a pre-faulted stack in plant and controller
  bool realtime() const noexcept { return clock == "realtime"; }
  // The watchdog deadline in force: lockstep 0.5 s, realtime 5 periods, unless set.
  double watchdog_deadline(double period) const {
    if (watchdog > 0.0) return watchdog;
    return realtime() ? 5.0 * period : 0.5;
  }
  // plant.backend gateway: the longest plant.watchdog real valves may have (a person may be strapped
  // to the joint): 0.1 s, or 5 periods when those are longer.
  static double gateway_bound(double period) { return 5.0 * period > 0.1 ? 5.0 * period : 0.1; }
};

// How pam-controller is scheduled with a realtime clock (controller.*): each as plant.* unless set,
// so that plant and controller can run on separate CPUs and priorities.
struct ControllerServiceSpec {
  int realtime_priority = -1;           // SCHED_FIFO priority; -1 = plant.realtime_priority, 0 = normal
  std::string realtime_cpus = "plant";  // "plant" = plant.realtime_cpus; "" = not pinned; a list or "last"
  // The settings in force, plant.* filled in where these say "as the plant".
  int priority(const PlantServiceSpec& p) const {
    return realtime_priority < 0 ? p.realtime_priority : realtime_priority;
  }
  const std::string& cpus(const PlantServiceSpec& p) const {
    return realtime_cpus == "plant" ? p.realtime_cpus : realtime_cpus;
  }
};

// The hardware gateway (plant.backend: gateway): how pam-plant talks to the rig's I/O module over
// Modbus TCP, how registers scale to volts and radians, when the sensor counts as faulty, and how
// the joint is brought to the start region between iterations. common/rig/README.md.
struct GatewaySpec {
  std::string host = "127.0.0.1";
  int port = 1502;
  int unit_id = 1;
  double connect_timeout = 2.0;    // [s]
  double response_timeout = 0.02;  // [s] one Modbus request
  // Outputs: two holding registers, counts = offset + volts * counts_per_volt (0-10 V on 0-32767).
  int valve_l_register = 0;
  int valve_r_register = 1;
  double valve_counts_per_volt = 3276.7;
  double valve_offset_counts = 0.0;
  // Input: the angle in input registers; angle = offset + direction * radians_per_count * counts.
  int angle_register = 0;
  std::string angle_encoding = "int32";  // int16 | uint16 | int32 (high word first) | float32 (high word first)
  double angle_radians_per_count = 9.587379924285257e-05;  // 2 pi / 65536: a 16-bit absolute encoder
  double angle_offset = 0.0;                               // [rad]
  int angle_direction = 1;                                 // +1 or -1
  int sequence_register = 2;        // input register the module increments per sensor update; -1 = none
  double sequence_period = 0.0002;  // [s] the module's sensor update period: the counter is then the time
                                    // of the reading (exact under jitter); 0 = use the gateway's clock
  // The one safe output of every stop path (a fault, the watchdog, SIGTERM, the end of a run, the
  // module's own watchdog): vent (both at 0 V, muscles empty, the joint limp) or preload (both at
  // u_o, the joint held stiff). vent since issue 24 (common/rig/README.md, "The safe output").
  std::string safe_output = "vent";
  // The I/O module's own communication watchdog, written and read back at every connection: no
  // Modbus write for module_watchdog seconds -> the module sets its outputs to the safe values
  // (safe_l/r_register), whether pam-plant is alive or not. 0: the module has none (a warning).
  double module_watchdog = 0.2;  // [s]
  int module_watchdog_register =
      -1;  // holding register of the watchdog time; -1: not set (an error if module_watchdog > 0)
  double module_watchdog_unit = 0.001;  // [s per count] of that register (WAGO 750-352: 0.1, Beckhoff BK9000: 0.001)
  int safe_l_register = -1;             // holding registers of the outputs' safe values (counts, as the valves');
  int safe_r_register = -1;             // -1: set with the module's own tool, not checked (a warning)
  bool allow_unsecured = false;         // true: run real valves with security.enabled false (a closed network)
  double velocity_omega = 300.0;        // [rad/s] bandwidth of the alpha-beta velocity estimator (lag 2/omega)
  // Sensor faults (each -> safe output, a fault event, latched until pamctl clear-fault).
  double angle_min = -3.0;  // [rad] valid range of the measured angle: a little beyond the
  double angle_max = 3.0;   // end stops (the emulator's: +-2.5), where the joint rests when safe
  double max_jump = 0.2;    // [rad] largest credible change between two samples
  double stuck_time = 0.5;  // [s] raw reading unchanged this long while running = stuck; 0 = off
  double stale_time = 0.1;  // [s] no fresh reading (sequence counter or failed reads) = stale
  // Homing: PID on the measured angle to plant.initial_state.x1, bounded, then hold.
  double homing_kp = 8.0;                   // [1/rad]
  double homing_ki = 8.0;                   // [1/(rad s)]
  double homing_kd = 1.5;                   // [s/rad]
  double homing_u_max = 2.0;                // bound of the homing input u of (1)
  double homing_speed = 1.0;                // [rad/s] the PID's reference moves to x1_0 this fast; 0 = a step
  double homing_acceleration = 2.0;         // [rad/s^2] the reference speeds up and slows down this fast; 0 = at once
  bool homing_feedforward = true;           // add the model's input (6) for the reference's motion (plant.pam.*)
  double homing_tolerance = 0.02;           // [rad] |x1 - x1_0| to count as in the start region
  double homing_velocity_tolerance = 0.05;  // [rad/s]
  double homing_hold = 0.3;                 // [s] in the region this long -> ready
  double homing_timeout = 10.0;             // [s] not ready by then -> fault
};

// security.*: DDS Security (authentication, access control, encryption) with the keystore's
// identities (common/bus/security.hpp).
struct SecuritySpec {
  bool enabled = true;  // security.enabled
};

// metrics.*: how an iteration is summed up (with the law's b_s and mu: Experiment::metrics_params()).
struct MetricsSpec {
  double settle_time = 2.0;  // metrics.settle_time [s]: max |e1| is also reported for t >= this
};

// memory.retention.*: what pam-memory keeps of each lineage (store::Retention,
// services/memory/memory_server.hpp's retention_of). Defaults: a 15-iteration run of blf at 0.1 ms
// (about 21 MB an iteration) keeps its 2 latest iterations, one at 1 ms (about 2 MB) keeps all 15.
struct RetentionSpec {
  int keep_latest = 2;  // the latest good iterations of every lineage, always kept (at least 2)
  int keep_every = 0;   // also every iteration that is a multiple of this (0: none)
  int max_mb = 48;      // the others, newest first, while all stored ones fit in this many MB (0: all)
};

}  // namespace pam::config
