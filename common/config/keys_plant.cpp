// The keys of the plant (model, initial state, disturbance, service), the valves, the hardware gateway
// and the metrics, each with its default (the value in Experiment{}), unit, range and description.
#include <cmath>

#include "config/backend_config.hpp"
#include "config/schema.hpp"
#include "math/law_factory.hpp"

namespace pam::config::schema_detail {

void add_plant_keys(std::vector<Entry>& s) {
  // --- plant
  std::vector<std::string> backends;
  for (const BackendConfig& b : backend_configs()) backends.emplace_back(b.name);
  s.push_back(text(
      "plant.backend", [](Experiment& x) -> std::string& { return x.plant_service.backend; }, backends,
      "sim: the model (6) of Section V; gateway: real valves and angle sensor over Modbus TCP (gateway.*, needs "
      "plant.clock realtime); "
      "sim_lag: the model with a first-order lag plant.valve_lag on each valve (the names of "
      "services/plant/backend_registry.cpp)"));
  s.push_back(real(
      "plant.valve_lag", [](Experiment& x) -> double& { return x.plant_service.valve_lag; }, 0, 1, false, false, "s",
      "plant.backend sim_lag: time constant of each valve's first-order lag, v' = (u - v) / valve_lag; 0 = none"));
  {
    Entry e;
    e.key = "plant.clock";
    e.kind = Kind::Text;
    e.choices = {"lockstep", "realtime"};
    e.description =
        "pam-plant: lockstep (one period per command, deterministic) or realtime (monotonic clock, hold last command)";
    e.set_text = [](Experiment& x, const std::string& v) { x.plant_service.clock = v; };
    e.get = [](const Experiment& x) { return x.plant_service.clock; };
    s.push_back(e);
  }
  s.push_back(integer(
      "plant.realtime_priority", [](Experiment& x) -> int& { return x.plant_service.realtime_priority; }, 0, 99, "",
      "realtime clock: SCHED_FIFO priority of pam-plant, pam-rig-emulator and (unless controller.realtime_priority "
      "says otherwise) pam-controller (root or CAP_SYS_NICE); 0 = normal"));
  s.push_back(text(
      "plant.realtime_cpus", [](Experiment& x) -> std::string& { return x.plant_service.realtime_cpus; }, {},
      "realtime clock: the CPUs pam-plant, pam-rig-emulator and (unless controller.realtime_cpus says "
      "otherwise) pam-controller run on (a list such as 1 or 2,3 or 0-3, or last = the highest online CPU; "
      "empty = no pinning); pam-memory and pam-monitor then keep to the other CPUs"));
  s.push_back(boolean(
      "plant.lock_memory", [](Experiment& x) -> bool& { return x.plant_service.lock_memory; },
      "realtime clock: pam-plant and pam-controller lock their memory (mlockall) and pre-fault their stack, "
      "so no page fault stalls the loop (needs root or LimitMEMLOCK=infinity; without it they say so and go on)"));
  s.push_back(real(
      "plant.watchdog", [](Experiment& x) -> double& { return x.plant_service.watchdog; }, 0, 60, false, false, "s",
      "pam-plant: no valid command for this long -> safe output; 0 = lockstep 0.5 s, realtime 5 periods; "
      "plant.backend gateway: at most 0.1 s or 5 periods, whichever is longer"));
  s.push_back(positive(
      "plant.alpha0", [](Experiment& x) -> double& { return x.plant.pam.alpha0; }, "",
      "pressure per valve volt (2) (Table 1: k0)"));
  s.push_back(any(
      "plant.alpha1", [](Experiment& x) -> double& { return x.plant.pam.alpha1; }, "",
      "force coefficient (3) (Table 1: k1)"));
  s.push_back(any(
      "plant.alpha2", [](Experiment& x) -> double& { return x.plant.pam.alpha2; }, "",
      "force coefficient (3) (Table 1: k2)"));
  s.push_back(any(
      "plant.alpha3", [](Experiment& x) -> double& { return x.plant.pam.alpha3; }, "",
      "force coefficient (3) (Table 1: k3)"));
  s.push_back(any(
      "plant.eps0", [](Experiment& x) -> double& { return x.plant.pam.eps0; }, "", "initial shrinking rate"));
  s.push_back(real(
      "plant.b_v", [](Experiment& x) -> double& { return x.plant.pam.b_v; }, 0, INFINITY, false, false, "",
      "damping coefficient"));
  s.push_back(positive(
      "plant.r", [](Experiment& x) -> double& { return x.plant.pam.r; }, "cm", "pulley radius"));
  s.push_back(positive(
      "plant.l0", [](Experiment& x) -> double& { return x.plant.pam.l0; }, "cm", "initial muscle length"));
  s.push_back(positive(
      "plant.J", [](Experiment& x) -> double& { return x.plant.pam.J; }, "kg cm^2", "moment of inertia"));
  {
    Entry e;
    e.key = "plant.substeps";
    e.kind = Kind::Integer;
    e.lo = 1, e.hi = 1000;
    e.description = "RK4 steps per control period (zero-order hold on the valves)";
    e.set_number = [](Experiment& x, double v) { x.plant.substeps = static_cast<int>(v); };
    e.get = [](const Experiment& x) { return std::to_string(x.plant.substeps); };
    s.push_back(e);
  }
  s.push_back(positive(
      "plant.x1_limit", [](Experiment& x) -> double& { return x.plant.x1_limit; }, "rad",
      "|x1| beyond this stops the run as diverged"));
  s.push_back(positive(
      "plant.x2_limit", [](Experiment& x) -> double& { return x.plant.x2_limit; }, "rad/s",
      "|x2| beyond this stops the run as diverged"));
  s.push_back(any(
      "plant.disturbance.c0", [](Experiment& x) -> double& { return x.plant.disturbance.c0; }, "",
      "d_v = c0 + c1 x1^2 x2^2 + c2 sin(x1) x2 + c3 sgn(x1 x2) + c4 rand1 (Section V: 2)"));
  s.push_back(any(
      "plant.disturbance.c1", [](Experiment& x) -> double& { return x.plant.disturbance.c1; }, "", "(Section V: 0.5)"));
  s.push_back(any(
      "plant.disturbance.c2", [](Experiment& x) -> double& { return x.plant.disturbance.c2; }, "", "(Section V: 0.8)"));
  s.push_back(any(
      "plant.disturbance.c3", [](Experiment& x) -> double& { return x.plant.disturbance.c3; }, "", "(Section V: 0.2)"));
  s.push_back(any(
      "plant.disturbance.c4", [](Experiment& x) -> double& { return x.plant.disturbance.c4; }, "",
      "noise amplitude, rand1 uniform on [0, 1) each period (Section V: 0.2)"));
  s.push_back(any(
      "plant.initial_state.x1", [](Experiment& x) -> double& { return x.plant.initial_state.x1; }, "rad",
      "x1(0) = x1 + x1_spread rand2 (Section V: 0.7)"));
  s.push_back(real(
      "plant.initial_state.x1_spread", [](Experiment& x) -> double& { return x.plant.initial_state.x1_spread; }, 0,
      INFINITY, false, false, "rad", "(Section V: 0.1)"));
  s.push_back(any(
      "plant.initial_state.x2", [](Experiment& x) -> double& { return x.plant.initial_state.x2; }, "rad/s",
      "x2(0) = x2 + x2_spread rand3 (Section V: -0.05)"));
  s.push_back(real(
      "plant.initial_state.x2_spread", [](Experiment& x) -> double& { return x.plant.initial_state.x2_spread; }, 0,
      INFINITY, false, false, "rad/s", "(Section V: 0.05)"));
  // --- valves (shared by the plant and the law)
  s.push_back(integer(
      "controller.realtime_priority", [](Experiment& x) -> int& { return x.controller_service.realtime_priority; }, -1,
      99, "",
      "realtime clock: SCHED_FIFO priority of pam-controller (its receive threads; its main thread one below); "
      "-1 = plant.realtime_priority, 0 = normal"));
  s.push_back(text(
      "controller.realtime_cpus", [](Experiment& x) -> std::string& { return x.controller_service.realtime_cpus; }, {},
      "realtime clock: the CPUs pam-controller runs on (a list such as 0 or 2,3, last, or empty = no pinning); "
      "plant = those of plant.realtime_cpus; pam-memory and pam-monitor keep off both"));
  s.push_back(positive(
      "valves.u_o", [](Experiment& x) -> double& { return x.plant.pam.u_o; }, "V",
      "preload voltage u_o of (1) (Table 1: u_p)"));
  s.push_back(positive(
      "valves.alpha_u", [](Experiment& x) -> double& { return x.plant.pam.alpha_u; }, "V",
      "voltage distribution coefficient of (1) (Table 1: k_u)"));
  s.push_back(any(
      "valves.v_min", [](Experiment& x) -> double& { return x.plant.valves.v_min; }, "V",
      "lowest valve voltage; commands below are clamped and counted"));
  s.push_back(any(
      "valves.v_max", [](Experiment& x) -> double& { return x.plant.valves.v_max; }, "V",
      "highest valve voltage; commands above are clamped and counted"));
  // --- the hardware gateway (plant.backend: gateway)
#define PAM_G(field) [](Experiment& x) -> decltype(x.gateway.field)& { return x.gateway.field; }
  s.push_back(text("gateway.host", PAM_G(host), {}, "IP address of the Modbus TCP I/O module"));
  s.push_back(integer("gateway.port", PAM_G(port), 1, 65535, "", "TCP port of the I/O module (Modbus: 502)"));
  s.push_back(integer("gateway.unit_id", PAM_G(unit_id), 0, 255, "", "Modbus unit (slave) id"));
  s.push_back(real("gateway.connect_timeout", PAM_G(connect_timeout), 0, 60, true, false, "s",
                   "give up connecting (and fail start-up) after this long"));
  s.push_back(real("gateway.response_timeout", PAM_G(response_timeout), 0, 5, true, false, "s",
                   "one Modbus request without an answer fails after this long"));
  s.push_back(integer("gateway.valve_l_register", PAM_G(valve_l_register), 0, 65535, "",
                      "holding register of the left valve's setpoint u_l"));
  s.push_back(integer("gateway.valve_r_register", PAM_G(valve_r_register), 0, 65535, "",
                      "holding register of the right valve's setpoint u_r"));
  s.push_back(positive("gateway.valve_counts_per_volt", PAM_G(valve_counts_per_volt), "1/V",
                       "output scaling: counts = offset + volts * this (0-10 V on 0-32767: 3276.7)"));
  s.push_back(any("gateway.valve_offset_counts", PAM_G(valve_offset_counts), "", "output counts at 0 V"));
  s.push_back(
      integer("gateway.angle_register", PAM_G(angle_register), 0, 65534, "", "first input register of the angle"));
  s.push_back(text("gateway.angle_encoding", PAM_G(angle_encoding), {"int16", "uint16", "int32", "float32"},
                   "angle registers: int16/uint16 (one), int32/float32 (two, high word first)"));
  s.push_back(real("gateway.angle_radians_per_count", PAM_G(angle_radians_per_count), 0, INFINITY, true, false, "rad",
                   "input scaling: angle = offset + direction * this * counts (16-bit encoder: 2 pi / 65536)"));
  s.push_back(any("gateway.angle_offset", PAM_G(angle_offset), "rad", "angle at 0 counts (calibration)"));
  s.push_back(integer("gateway.angle_direction", PAM_G(angle_direction), -1, 1, "",
                      "+1, or -1 when the sensor counts the other way"));
  s.push_back(integer("gateway.sequence_register", PAM_G(sequence_register), -1, 65535, "",
                      "input register the module increments on each sensor update (stale check); -1 = none"));
  s.push_back(real(
      "gateway.sequence_period", PAM_G(sequence_period), 0, 1, false, false, "s",
      "the module's sensor update period: readings are timed by the counter (exact under jitter); 0 = by the clock"));
  s.push_back(
      text("gateway.safe_output", PAM_G(safe_output), {"vent", "preload"},
           "the one safe output of a fault, the watchdog, a stop, the end of a run and the module's own "
           "watchdog: vent (both valves at 0 V, the joint limp; the default) or preload (both at u_o, the joint "
           "held stiff)"));
  s.push_back(real("gateway.module_watchdog", PAM_G(module_watchdog), 0, 10, false, false, "s",
                   "the I/O module's own watchdog, written at every connection and read back: no write this long -> "
                   "its outputs at the safe values, even with pam-plant dead; 0 = the module has none (a warning at "
                   "every start); else at least 0.05 s and 4 trial periods"));
  s.push_back(integer("gateway.module_watchdog_register", PAM_G(module_watchdog_register), -1, 65535, "",
                      "holding register of the module's watchdog time (WAGO 750-352: 4096, Beckhoff BK9000: 4384; "
                      "the module's manual); -1 = not given, refused while gateway.module_watchdog > 0"));
  s.push_back(real("gateway.module_watchdog_unit", PAM_G(module_watchdog_unit), 0, 10, true, false, "s",
                   "seconds per count of that register (WAGO 750-352: 0.1, Beckhoff BK9000: 0.001)"));
  s.push_back(integer("gateway.safe_l_register", PAM_G(safe_l_register), -1, 65535, "",
                      "holding register of the left output's safe value (the module applies it when its watchdog "
                      "trips), written with gateway.safe_output and read back; -1 = set with the module's own tool "
                      "(not checked: a warning at every start)"));
  s.push_back(integer("gateway.safe_r_register", PAM_G(safe_r_register), -1, 65535, "",
                      "holding register of the right output's safe value; -1 as gateway.safe_l_register"));
  s.push_back(boolean("gateway.allow_unsecured", PAM_G(allow_unsecured),
                      "run real valves with security.enabled false (a closed network, or discovery servers, which "
                      "need security off on Fast DDS 2.9.1); false: such an experiment is refused"));
  s.push_back(positive("gateway.velocity_omega", PAM_G(velocity_omega), "rad/s",
                       "bandwidth of the alpha-beta velocity estimate (lag 2/omega)"));
  s.push_back(any("gateway.angle_min", PAM_G(angle_min), "rad",
                  "lowest valid angle (a little beyond the end stop); below is a sensor fault"));
  s.push_back(any("gateway.angle_max", PAM_G(angle_max), "rad",
                  "highest valid angle (a little beyond the end stop); above is a sensor fault"));
  s.push_back(
      positive("gateway.max_jump", PAM_G(max_jump), "rad", "a larger change between two readings is a sensor fault"));
  s.push_back(real("gateway.stuck_time", PAM_G(stuck_time), 0, INFINITY, false, false, "s",
                   "raw angle unchanged this long while running is a sensor fault; 0 = off"));
  s.push_back(positive("gateway.stale_time", PAM_G(stale_time), "s",
                       "no fresh reading this long (failed reads, sequence counter still) is a sensor fault"));
  s.push_back(
      real("gateway.homing.kp", PAM_G(homing_kp), 0, INFINITY, false, false, "1/rad", "homing PID: proportional gain"));
  s.push_back(
      real("gateway.homing.ki", PAM_G(homing_ki), 0, INFINITY, false, false, "1/(rad s)", "homing PID: integral gain"));
  s.push_back(
      real("gateway.homing.kd", PAM_G(homing_kd), 0, INFINITY, false, false, "s/rad", "homing PID: derivative gain"));
  s.push_back(positive("gateway.homing.u_max", PAM_G(homing_u_max), "", "bound of the homing input u of (1)"));
  s.push_back(real("gateway.homing.speed", PAM_G(homing_speed), 0, INFINITY, false, false, "rad/s",
                   "the PID's reference moves from where the joint is to plant.initial_state.x1 this fast (bounds "
                   "the swing from an end stop); 0 = a step to it"));
  s.push_back(real("gateway.homing.acceleration", PAM_G(homing_acceleration), 0, INFINITY, false, false, "rad/s^2",
                   "the reference speeds up to gateway.homing.speed and slows down to arrive at rest this fast; "
                   "0 = at once (it stops dead at the start angle and the joint swings past)"));
  s.push_back(boolean("gateway.homing.feedforward", PAM_G(homing_feedforward),
                      "add to the PID the input that model (6) with plant.pam.* needs for the reference's motion "
                      "(no disturbance), so that the PID only corrects the model's error; false = the PID alone"));
  s.push_back(positive("gateway.homing.tolerance", PAM_G(homing_tolerance), "rad",
                       "|x1 - plant.initial_state.x1| counted as in the start region"));
  s.push_back(positive("gateway.homing.velocity_tolerance", PAM_G(homing_velocity_tolerance), "rad/s",
                       "|x2| counted as at rest"));
  s.push_back(real("gateway.homing.hold", PAM_G(homing_hold), 0, INFINITY, false, false, "s",
                   "in the region this long -> ready"));
  s.push_back(positive("gateway.homing.timeout", PAM_G(homing_timeout), "s", "not ready by then -> fault"));
#undef PAM_G
  s.push_back(real(
      "metrics.settle_time", [](Experiment& x) -> double& { return x.metrics.settle_time; }, 0, INFINITY, false, false,
      "s", "max_abs_e1_after_2s counts samples from this time on"));
  // What pam-memory keeps (store::Retention; tests/README.md, "The store").
  s.push_back(integer(
      "memory.retention.keep_latest", [](Experiment& x) -> int& { return x.retention.keep_latest; }, 2, 1000000, "",
      "the latest good iterations of every lineage, always kept (at least 2: a damaged "
      "latest one falls back to the one before)"));
  s.push_back(integer(
      "memory.retention.keep_every", [](Experiment& x) -> int& { return x.retention.keep_every; }, 0, 1000000, "",
      "also keep every iteration that is a multiple of this, whatever the size (0: none)"));
  s.push_back(integer(
      "memory.retention.max_mb", [](Experiment& x) -> int& { return x.retention.max_mb; }, 0, 1000000, "MB",
      "the other iterations are kept, newest first, while all stored ones fit in this many MB "
      "(10^6 bytes); older ones are deleted after each commit (0: keep them all)"));
  s.push_back(boolean(
      "security.enabled", [](Experiment& x) -> bool& { return x.security.enabled; },
      "DDS Security: only the keystore's identities join, each writes and reads only its topics "
      "(deploy/security/access.conf); false: plain DDS, for a dashboard without a certificate"));
}

}  // namespace pam::config::schema_detail

// --- the config side of the plant backend registry (backend_config.hpp): one row per backend of
// services/plant/backend_registry.cpp
namespace pam::config {

const std::vector<BackendConfig>& backend_configs() {
  // name, check
  static const std::vector<BackendConfig> rows = {
      {"sim", nullptr},
      {"gateway", check_gateway},
      {"sim_lag", nullptr},
  };
  return rows;
}

const BackendConfig* find_backend_config(const std::string& name) noexcept {
  for (const BackendConfig& b : backend_configs())
    if (name == b.name) return &b;
  return nullptr;
}

}  // namespace pam::config
