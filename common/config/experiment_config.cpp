#include "config/experiment_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <cstdio>
#include <functional>
#include <iterator>
#include <limits>
#include <sstream>

#include "io/reference_csv.hpp"

namespace pam::config {

namespace {

enum class Kind { Real, Integer, Text, RealList };

struct Entry {
  std::string key;
  Kind kind = Kind::Real;
  double lo = -INFINITY, hi = INFINITY;  // numbers: accepted range
  bool lo_open = false, hi_open = false;
  std::vector<std::string> choices;      // text: accepted values
  std::string unit, description;
  std::function<void(Experiment&, double)> set_number;
  std::function<void(Experiment&, const std::string&)> set_text;
  std::function<void(Experiment&, const std::vector<double>&)> set_list;
  std::function<std::string(const Experiment&)> get;
  // Keys added after stored lineages existed: part of the lineage hash only when they differ
  // from their default, so an upgrade does not orphan the profiles already stored.
  bool hashed_only_if_changed = false;
};

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

std::string range_text(const Entry& e) {
  if (e.kind == Kind::Text && e.choices.empty()) return "text";
  if (e.kind == Kind::Text) {
    std::string s = "one of ";
    for (std::size_t i = 0; i < e.choices.size(); ++i) s += (i ? ", " : "") + e.choices[i];
    return s;
  }
  if (e.kind == Kind::RealList) return "increasing list of numbers";
  const bool has_lo = std::isfinite(e.lo), has_hi = std::isfinite(e.hi);
  if (has_lo && has_hi) return (e.lo_open ? "(" : "[") + fmt(e.lo) + ", " + fmt(e.hi) + (e.hi_open ? ")" : "]");
  if (has_lo) return std::string(e.lo_open ? "> " : ">= ") + fmt(e.lo);
  if (has_hi) return std::string(e.hi_open ? "< " : "<= ") + fmt(e.hi);
  return "any finite number";
}

// Builders, so the table below reads as a schema.
using RealRef = double& (*)(Experiment&);
Entry real(const char* key, RealRef ref, double lo, double hi, bool lo_open, bool hi_open,
           const char* unit, const char* description) {
  Entry e;
  e.key = key;
  e.kind = Kind::Real;
  e.lo = lo, e.hi = hi, e.lo_open = lo_open, e.hi_open = hi_open;
  e.unit = unit;
  e.description = description;
  e.set_number = [ref](Experiment& x, double v) { ref(x) = v; };
  e.get = [ref](const Experiment& x) { return fmt(ref(const_cast<Experiment&>(x))); };
  return e;
}
Entry positive(const char* key, RealRef ref, const char* unit, const char* description) {
  return real(key, ref, 0.0, INFINITY, true, false, unit, description);
}
Entry any(const char* key, RealRef ref, const char* unit, const char* description) {
  return real(key, ref, -INFINITY, INFINITY, false, false, unit, description);
}

using IntRef = int& (*)(Experiment&);
Entry integer(const char* key, IntRef ref, double lo, double hi, const char* unit, const char* description) {
  Entry e;
  e.key = key;
  e.kind = Kind::Integer;
  e.lo = lo, e.hi = hi;
  e.unit = unit;
  e.description = description;
  e.set_number = [ref](Experiment& x, double v) { ref(x) = static_cast<int>(v); };
  e.get = [ref](const Experiment& x) { return std::to_string(ref(const_cast<Experiment&>(x))); };
  return e;
}
using BoolRef = bool& (*)(Experiment&);
Entry boolean(const char* key, BoolRef ref, const char* description) {
  Entry e;
  e.key = key;
  e.kind = Kind::Text;
  e.choices = {"false", "true"};
  e.description = description;
  e.set_text = [ref](Experiment& x, const std::string& v) { ref(x) = v == "true"; };
  e.get = [ref](const Experiment& x) { return std::string(ref(const_cast<Experiment&>(x)) ? "true" : "false"); };
  return e;
}
using TextRef = std::string& (*)(Experiment&);
Entry text(const char* key, TextRef ref, std::vector<std::string> choices, const char* description) {
  Entry e;
  e.key = key;
  e.kind = Kind::Text;
  e.choices = std::move(choices);
  e.description = description;
  e.set_text = [ref](Experiment& x, const std::string& v) { ref(x) = v; };
  e.get = [ref](const Experiment& x) { return ref(const_cast<Experiment&>(x)); };
  return e;
}

std::vector<Entry> build_schema() {
  std::vector<Entry> s;
  // --- rig and trial
  {
    Entry e;
    e.key = "rig";
    e.kind = Kind::Text;
    e.description = "name of the rig (part of topic names and of the learning lineage)";
    e.set_text = [](Experiment& x, const std::string& v) { x.rig = v; };
    e.get = [](const Experiment& x) { return x.rig; };
    s.push_back(e);
  }
  s.push_back(positive("trial.duration", [](Experiment& x) -> double& { return x.trial.duration; },
                       "s", "length T of one iteration"));
  s.push_back(real("trial.period", [](Experiment& x) -> double& { return x.trial.period; }, 1e-6, 0.1,
                   false, false, "s", "control period Ts (one sample); see README: Period sweep"));
  {
    Entry e;
    e.key = "trial.iterations";
    e.kind = Kind::Integer;
    e.lo = 1, e.hi = 1000000;
    e.description = "number of iterations to run";
    e.set_number = [](Experiment& x, double v) { x.trial.iterations = static_cast<std::uint32_t>(v); };
    e.get = [](const Experiment& x) { return std::to_string(x.trial.iterations); };
    s.push_back(e);
  }
  {
    Entry e;
    e.key = "trial.seed";
    e.kind = Kind::Integer;
    e.lo = 0, e.hi = 9007199254740992.0;  // 2^53: every seed is exact in the file and the flag
    e.description = "seed of every random number (initial state, disturbance noise)";
    e.set_number = [](Experiment& x, double v) { x.trial.seed = static_cast<std::uint64_t>(v); };
    e.get = [](const Experiment& x) { return std::to_string(x.trial.seed); };
    s.push_back(e);
  }
  // --- reference
  {
    Entry e;
    e.key = "reference.kind";
    e.kind = Kind::Text;
    e.choices = {"cosine", "csv"};
    e.description = "cosine: offset + amplitude cos(2 pi t / period); csv: a table from reference.file";
    e.set_text = [](Experiment& x, const std::string& v) { x.reference.kind = v; };
    e.get = [](const Experiment& x) { return x.reference.kind; };
    s.push_back(e);
  }
  s.push_back(any("reference.amplitude", [](Experiment& x) -> double& { return x.reference.amplitude; },
                  "rad", "cosine amplitude (Section V: 0.5)"));
  s.push_back(positive("reference.period", [](Experiment& x) -> double& { return x.reference.period; },
                       "s", "cosine period (Section V: 5, i.e. pi t / 2.5)"));
  s.push_back(any("reference.offset", [](Experiment& x) -> double& { return x.reference.offset; }, "rad",
                  "cosine offset"));
  {
    Entry e;
    e.key = "reference.file";
    e.kind = Kind::Text;
    e.description = "CSV trajectory (header, then time[s],angle[rad][,velocity][,acceleration]); relative to the experiment file";
    e.set_text = [](Experiment& x, const std::string& v) { x.reference.file = v; };
    e.get = [](const Experiment& x) { return x.reference.file; };
    s.push_back(e);
  }
  // --- law
  {
    Entry e;
    e.key = "law.name";
    e.kind = Kind::Text;
    e.choices = {"blf", "unconstrained", "fixed-layer", "pd-ilc"};
    e.description = "blf (22)-(28), unconstrained (59)-(65), fixed-layer (66)-(72), pd-ilc baseline";
    e.set_text = [](Experiment& x, const std::string& v) { x.law.kind = *math::law_kind_from_name(v); };
    e.get = [](const Experiment& x) { return std::string(math::law_name(x.law.kind)); };
    s.push_back(e);
  }
  s.push_back(positive("law.lambda", [](Experiment& x) -> double& { return x.law.adaptive.lambda; }, "1/s",
                       "filtering error s = lambda e1 + e2"));
  s.push_back(positive("law.mu", [](Experiment& x) -> double& { return x.law.adaptive.mu; }, "1/s",
                       "decay of the boundary layer phi = |s(0)| e^{-mu t} (13)"));
  s.push_back(positive("law.gamma1", [](Experiment& x) -> double& { return x.law.adaptive.gamma1; }, "",
                       "feedback gain (23)"));
  s.push_back(positive("law.gamma2", [](Experiment& x) -> double& { return x.law.adaptive.gamma2; }, "",
                       "learning gain of w (25)"));
  s.push_back(positive("law.gamma3", [](Experiment& x) -> double& { return x.law.adaptive.gamma3; }, "",
                       "learning gain of the fuzzy weights theta (26)"));
  s.push_back(positive("law.gamma4", [](Experiment& x) -> double& { return x.law.adaptive.gamma4; }, "",
                       "learning gain of rho (27)"));
  s.push_back(positive("law.gamma5", [](Experiment& x) -> double& { return x.law.adaptive.gamma5; }, "",
                       "learning gain of varrho (28)"));
  s.push_back(positive("law.b_s", [](Experiment& x) -> double& { return x.law.adaptive.b_s; }, "1/s",
                       "barrier: |s_phi| < b_s on every iteration (15)"));
  s.push_back(positive("law.eta", [](Experiment& x) -> double& { return x.law.adaptive.eta; }, "1/s",
                       "fixed boundary layer of fixed-layer (Comparison B)"));
  s.push_back(any("law.bounds.w_min", [](Experiment& x) -> double& { return x.law.adaptive.w_min; }, "",
                  "lower sat bound of w (25)"));
  s.push_back(any("law.bounds.w_max", [](Experiment& x) -> double& { return x.law.adaptive.w_max; }, "",
                  "upper sat bound of w (25)"));
  s.push_back(any("law.bounds.theta_min", [](Experiment& x) -> double& { return x.law.adaptive.theta_min; },
                  "", "lower sat bound of theta (26)"));
  s.push_back(any("law.bounds.theta_max", [](Experiment& x) -> double& { return x.law.adaptive.theta_max; },
                  "", "upper sat bound of theta (26)"));
  s.push_back(positive("law.bounds.rho_max", [](Experiment& x) -> double& { return x.law.adaptive.rho_max; },
                       "", "upper sat bound of rho (27); true rho = g2/g1 = 0.008"));
  s.push_back(positive("law.bounds.varrho_max",
                       [](Experiment& x) -> double& { return x.law.adaptive.varrho_max; }, "",
                       "upper sat bound of varrho (28)"));
  for (int input = 0; input < 2; ++input) {
    const std::string name = input == 0 ? "x1" : "x2";
    Entry c;
    c.key = "law.fuzzy." + name + ".centres";
    c.kind = Kind::RealList;
    c.unit = input == 0 ? "rad" : "rad/s";
    c.description = "centres of the Gaussian sets on " + name + " (Section V: -1.5..1.5 step 0.5)";
    c.set_list = [input](Experiment& x, const std::vector<double>& v) { x.law.adaptive.fuzzy[input].centres = v; };
    c.get = [input](const Experiment& x) {
      std::string t = "[";
      for (std::size_t i = 0; i < x.law.adaptive.fuzzy[input].centres.size(); ++i)
        t += (i ? ", " : "") + fmt(x.law.adaptive.fuzzy[input].centres[i]);
      return t + "]";
    };
    s.push_back(c);
    Entry w;
    w.key = "law.fuzzy." + name + ".width";
    w.kind = Kind::Real;
    w.lo = 0, w.lo_open = true;
    w.unit = c.unit;
    w.description = "width (standard deviation) of the Gaussian sets on " + name;
    w.set_number = [input](Experiment& x, double v) { x.law.adaptive.fuzzy[input].width = v; };
    w.get = [input](const Experiment& x) { return fmt(x.law.adaptive.fuzzy[input].width); };
    s.push_back(w);
  }
  {
    Entry e;
    e.key = "law.safeguard.mode";
    e.kind = Kind::Text;
    e.choices = {"off", "cap", "normalize"};
    e.description = "discrete-time safeguard of blf: off (paper as printed), cap, normalize";
    e.set_text = [](Experiment& x, const std::string& v) {
      x.law.adaptive.safeguard = v == "cap" ? math::SafeguardMode::Cap
                                 : v == "normalize" ? math::SafeguardMode::Normalize
                                                    : math::SafeguardMode::Off;
    };
    e.get = [](const Experiment& x) {
      switch (x.law.adaptive.safeguard) {
        case math::SafeguardMode::Cap: return std::string("cap");
        case math::SafeguardMode::Normalize: return std::string("normalize");
        default: return std::string("off");
      }
    };
    s.push_back(e);
  }
  s.push_back(real("law.safeguard.kappa", [](Experiment& x) -> double& { return x.law.adaptive.kappa; }, 0.0,
                   2.0, true, true, "", "bound of the per-sample learning loop gain"));
  s.push_back(positive("law.safeguard.g1_max", [](Experiment& x) -> double& { return x.law.adaptive.g1_max; },
                       "", "upper bound of the input gain g1 (Section V: g1 = 3.6)"));
  s.push_back(real("law.pd_ilc.kp", [](Experiment& x) -> double& { return x.law.pd.kp; }, 0, INFINITY, false,
                   false, "V/rad", "pd-ilc learning gain on e1"));
  s.push_back(real("law.pd_ilc.kd", [](Experiment& x) -> double& { return x.law.pd.kd; }, 0, INFINITY, false,
                   false, "V s/rad", "pd-ilc learning gain on e2"));
  s.push_back(real("law.pd_ilc.kp_fb", [](Experiment& x) -> double& { return x.law.pd.kp_fb; }, 0, INFINITY,
                   false, false, "V/rad", "pd-ilc current-iteration feedback gain on e1"));
  s.push_back(real("law.pd_ilc.kd_fb", [](Experiment& x) -> double& { return x.law.pd.kd_fb; }, 0, INFINITY,
                   false, false, "V s/rad", "pd-ilc current-iteration feedback gain on e2"));
  s.push_back(real("law.pd_ilc.q_cutoff_hz", [](Experiment& x) -> double& { return x.law.pd.q_cutoff_hz; }, 0,
                   INFINITY, false, false, "Hz", "zero-phase Q filter cut-off between iterations; 0 = off"));
  // --- the robust variant of the adaptive laws (issue 9; common/math/ROBUST_LEARNING.md): all off
  // by default, so Section V runs as printed; hashed into the lineage only when changed.
  {
    std::vector<Entry> robust;
    robust.push_back(real("law.robust.q_cutoff_hz", [](Experiment& x) -> double& { return x.law.adaptive.robust.q_cutoff_hz; },
                          0, INFINITY, false, false, "Hz",
                          "zero-phase low-pass Q of the learned profile along time between iterations; 0 = off"));
    robust.push_back(real("law.robust.leakage", [](Experiment& x) -> double& { return x.law.adaptive.robust.leakage; },
                          0, 1, false, true, "",
                          "leakage per iteration: the learned profile decays by this fraction towards 0; 0 = off"));
    robust.push_back(real("law.robust.dead_zone", [](Experiment& x) -> double& { return x.law.adaptive.robust.dead_zone; },
                          0, INFINITY, false, false, "1/s",
                          "no learning from |s_phi| below this (the noise level); 0 = off"));
    robust.push_back(real("law.robust.learn_after", [](Experiment& x) -> double& { return x.law.adaptive.robust.learn_after; },
                          0, INFINITY, false, false, "s",
                          "no learning before this time of each iteration (the initial transient); 0 = off"));
    robust.push_back(boolean("law.robust.projection", [](Experiment& x) -> bool& { return x.law.adaptive.robust.projection; },
                             "keep the learned parameters inside law.bounds after each update (not only before)"));
    for (auto& r : robust) {
      r.hashed_only_if_changed = true;
      s.push_back(std::move(r));
    }
  }
  // --- plant
  s.push_back(text("plant.backend", [](Experiment& x) -> std::string& { return x.plant_backend; }, {"sim", "gateway"},
                   "sim: the model (6) of Section V; gateway: real valves and angle sensor over Modbus TCP (gateway.*, needs plant.clock realtime)"));
  {
    Entry e;
    e.key = "plant.clock";
    e.kind = Kind::Text;
    e.choices = {"lockstep", "realtime"};
    e.description = "pam-plant: lockstep (one period per command, deterministic) or realtime (monotonic clock, hold last command)";
    e.set_text = [](Experiment& x, const std::string& v) { x.plant_service.clock = v; };
    e.get = [](const Experiment& x) { return x.plant_service.clock; };
    s.push_back(e);
  }
  s.push_back(integer("plant.realtime_priority", [](Experiment& x) -> int& { return x.plant_service.realtime_priority; }, 0, 99, "",
                      "realtime clock: SCHED_FIFO priority of pam-plant, pam-controller and pam-rig-emulator (root or CAP_SYS_NICE); 0 = normal"));
  s.push_back(real("plant.watchdog", [](Experiment& x) -> double& { return x.plant_service.watchdog; }, 0, 60,
                   false, false, "s", "pam-plant: no valid command for this long -> safe output; 0 = lockstep 0.5 s, realtime 5 periods"));
  s.push_back(positive("plant.alpha0", [](Experiment& x) -> double& { return x.plant.pam.alpha0; }, "",
                       "pressure per valve volt (2) (Table 1: k0)"));
  s.push_back(any("plant.alpha1", [](Experiment& x) -> double& { return x.plant.pam.alpha1; }, "",
                  "force coefficient (3) (Table 1: k1)"));
  s.push_back(any("plant.alpha2", [](Experiment& x) -> double& { return x.plant.pam.alpha2; }, "",
                  "force coefficient (3) (Table 1: k2)"));
  s.push_back(any("plant.alpha3", [](Experiment& x) -> double& { return x.plant.pam.alpha3; }, "",
                  "force coefficient (3) (Table 1: k3)"));
  s.push_back(any("plant.eps0", [](Experiment& x) -> double& { return x.plant.pam.eps0; }, "",
                  "initial shrinking rate"));
  s.push_back(real("plant.b_v", [](Experiment& x) -> double& { return x.plant.pam.b_v; }, 0, INFINITY, false,
                   false, "", "damping coefficient"));
  s.push_back(positive("plant.r", [](Experiment& x) -> double& { return x.plant.pam.r; }, "cm", "pulley radius"));
  s.push_back(positive("plant.l0", [](Experiment& x) -> double& { return x.plant.pam.l0; }, "cm",
                       "initial muscle length"));
  s.push_back(positive("plant.J", [](Experiment& x) -> double& { return x.plant.pam.J; }, "kg cm^2",
                       "moment of inertia"));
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
  s.push_back(positive("plant.x1_limit", [](Experiment& x) -> double& { return x.plant.x1_limit; }, "rad",
                       "|x1| beyond this stops the run as diverged"));
  s.push_back(positive("plant.x2_limit", [](Experiment& x) -> double& { return x.plant.x2_limit; }, "rad/s",
                       "|x2| beyond this stops the run as diverged"));
  s.push_back(any("plant.disturbance.c0", [](Experiment& x) -> double& { return x.plant.disturbance.c0; }, "",
                  "d_v = c0 + c1 x1^2 x2^2 + c2 sin(x1) x2 + c3 sgn(x1 x2) + c4 rand1 (Section V: 2)"));
  s.push_back(any("plant.disturbance.c1", [](Experiment& x) -> double& { return x.plant.disturbance.c1; }, "",
                  "(Section V: 0.5)"));
  s.push_back(any("plant.disturbance.c2", [](Experiment& x) -> double& { return x.plant.disturbance.c2; }, "",
                  "(Section V: 0.8)"));
  s.push_back(any("plant.disturbance.c3", [](Experiment& x) -> double& { return x.plant.disturbance.c3; }, "",
                  "(Section V: 0.2)"));
  s.push_back(any("plant.disturbance.c4", [](Experiment& x) -> double& { return x.plant.disturbance.c4; }, "",
                  "noise amplitude, rand1 uniform on [0, 1) each period (Section V: 0.2)"));
  s.push_back(any("plant.initial_state.x1", [](Experiment& x) -> double& { return x.plant.initial.x1_0; },
                  "rad", "x1(0) = x1 + x1_spread rand2 (Section V: 0.7)"));
  s.push_back(real("plant.initial_state.x1_spread",
                   [](Experiment& x) -> double& { return x.plant.initial.x1_spread; }, 0, INFINITY, false,
                   false, "rad", "(Section V: 0.1)"));
  s.push_back(any("plant.initial_state.x2", [](Experiment& x) -> double& { return x.plant.initial.x2_0; },
                  "rad/s", "x2(0) = x2 + x2_spread rand3 (Section V: -0.05)"));
  s.push_back(real("plant.initial_state.x2_spread",
                   [](Experiment& x) -> double& { return x.plant.initial.x2_spread; }, 0, INFINITY, false,
                   false, "rad/s", "(Section V: 0.05)"));
  // --- valves (shared by the plant and the law)
  s.push_back(positive("valves.u_o", [](Experiment& x) -> double& { return x.plant.pam.u_o; }, "V",
                       "preload voltage u_o of (1) (Table 1: u_p)"));
  s.push_back(positive("valves.alpha_u", [](Experiment& x) -> double& { return x.plant.pam.alpha_u; }, "V",
                       "voltage distribution coefficient of (1) (Table 1: k_u)"));
  s.push_back(any("valves.v_min", [](Experiment& x) -> double& { return x.plant.valves.v_min; }, "V",
                  "lowest valve voltage; commands below are clamped and counted"));
  s.push_back(any("valves.v_max", [](Experiment& x) -> double& { return x.plant.valves.v_max; }, "V",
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
  s.push_back(integer("gateway.angle_register", PAM_G(angle_register), 0, 65534, "",
                      "first input register of the angle"));
  s.push_back(text("gateway.angle_encoding", PAM_G(angle_encoding), {"int16", "uint16", "int32", "float32"},
                   "angle registers: int16/uint16 (one), int32/float32 (two, high word first)"));
  s.push_back(real("gateway.angle_radians_per_count", PAM_G(angle_radians_per_count), 0, INFINITY, true, false,
                   "rad", "input scaling: angle = offset + direction * this * counts (16-bit encoder: 2 pi / 65536)"));
  s.push_back(any("gateway.angle_offset", PAM_G(angle_offset), "rad", "angle at 0 counts (calibration)"));
  s.push_back(integer("gateway.angle_direction", PAM_G(angle_direction), -1, 1, "",
                      "+1, or -1 when the sensor counts the other way"));
  s.push_back(integer("gateway.sequence_register", PAM_G(sequence_register), -1, 65535, "",
                      "input register the module increments on each sensor update (stale check); -1 = none"));
  s.push_back(real("gateway.sequence_period", PAM_G(sequence_period), 0, 1, false, false, "s",
                   "the module's sensor update period: readings are timed by the counter (exact under jitter); 0 = by the clock"));
  s.push_back(text("gateway.safe_output", PAM_G(safe_output), {"preload", "vent"},
                   "what a fault, the watchdog and exit apply: preload (both valves at u_o) or vent (both at 0 V)"));
  s.push_back(positive("gateway.velocity_omega", PAM_G(velocity_omega), "rad/s",
                       "bandwidth of the alpha-beta velocity estimate (lag 2/omega)"));
  s.push_back(any("gateway.angle_min", PAM_G(angle_min), "rad", "lowest valid angle (a little beyond the end stop); below is a sensor fault"));
  s.push_back(any("gateway.angle_max", PAM_G(angle_max), "rad", "highest valid angle (a little beyond the end stop); above is a sensor fault"));
  s.push_back(positive("gateway.max_jump", PAM_G(max_jump), "rad", "a larger change between two readings is a sensor fault"));
  s.push_back(real("gateway.stuck_time", PAM_G(stuck_time), 0, INFINITY, false, false, "s",
                   "raw angle unchanged this long while running is a sensor fault; 0 = off"));
  s.push_back(positive("gateway.stale_time", PAM_G(stale_time), "s",
                       "no fresh reading this long (failed reads, sequence counter still) is a sensor fault"));
  s.push_back(real("gateway.homing.kp", PAM_G(homing_kp), 0, INFINITY, false, false, "1/rad", "homing PID: proportional gain"));
  s.push_back(real("gateway.homing.ki", PAM_G(homing_ki), 0, INFINITY, false, false, "1/(rad s)", "homing PID: integral gain"));
  s.push_back(real("gateway.homing.kd", PAM_G(homing_kd), 0, INFINITY, false, false, "s/rad", "homing PID: derivative gain"));
  s.push_back(positive("gateway.homing.u_max", PAM_G(homing_u_max), "", "bound of the homing input u of (1)"));
  s.push_back(positive("gateway.homing.tolerance", PAM_G(homing_tolerance), "rad",
                       "|x1 - plant.initial_state.x1| counted as in the start region"));
  s.push_back(positive("gateway.homing.velocity_tolerance", PAM_G(homing_velocity_tolerance), "rad/s",
                       "|x2| counted as at rest"));
  s.push_back(real("gateway.homing.hold", PAM_G(homing_hold), 0, INFINITY, false, false, "s",
                   "in the region this long -> ready"));
  s.push_back(positive("gateway.homing.timeout", PAM_G(homing_timeout), "s", "not ready by then -> fault"));
#undef PAM_G
  s.push_back(real("metrics.settle_time", [](Experiment& x) -> double& { return x.settle_time; }, 0, INFINITY,
                   false, false, "s", "max_abs_e1_after_2s counts samples from this time on"));
  return s;
}

const std::vector<Entry>& schema() {
  static const std::vector<Entry> s = build_schema();
  return s;
}

const Entry* find(const std::string& key) {
  for (const auto& e : schema())
    if (e.key == key) return &e;
  return nullptr;
}

[[noreturn]] void fail(const std::string& key, const std::string& value, const std::string& why) {
  throw ConfigError(key, "config: " + key + " = '" + value + "': " + why);
}

double parse_number(const Entry& e, const std::string& text) {
  double v = 0.0;
  std::size_t used = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  while (used < text.size() && std::isspace(static_cast<unsigned char>(text[used]))) ++used;
  if (text.empty() || used != text.size() || !std::isfinite(v))
    fail(e.key, text, std::string("not a ") + (e.kind == Kind::Integer ? "whole number" : "finite number") +
                          "; accepted: " + range_text(e));
  if (e.kind == Kind::Integer && v != std::floor(v))
    fail(e.key, text, "not a whole number; accepted: " + range_text(e));
  const bool below = e.lo_open ? !(v > e.lo) : !(v >= e.lo);
  const bool above = e.hi_open ? !(v < e.hi) : !(v <= e.hi);
  if (below || above)
    fail(e.key, text, "out of range; accepted: " + range_text(e) + (e.unit.empty() ? "" : " " + e.unit) +
                          " (" + e.description + ")");
  return v;
}

void set_entry(Experiment& x, const Entry& e, const std::string& text) {
  switch (e.kind) {
    case Kind::Real:
    case Kind::Integer:
      e.set_number(x, parse_number(e, text));
      return;
    case Kind::Text:
      if (!e.choices.empty() && std::find(e.choices.begin(), e.choices.end(), text) == e.choices.end())
        fail(e.key, text, "not accepted; accepted: " + range_text(e));
      e.set_text(x, text);
      return;
    case Kind::RealList:
      fail(e.key, text, "expects a YAML list of numbers, e.g. [-1, 0, 1]");
  }
}

void walk(Experiment& x, const YAML::Node& node, const std::string& prefix) {
  for (const auto& item : node) {
    const std::string key = (prefix.empty() ? "" : prefix + ".") + item.first.as<std::string>();
    const YAML::Node& value = item.second;
    const Entry* e = find(key);
    if (!e) {
      if (value.IsMap()) {
        bool is_section = false;
        for (const auto& s : schema()) is_section = is_section || s.key.rfind(key + ".", 0) == 0;
        if (is_section) {
          walk(x, value, key);
          continue;
        }
      }
      throw ConfigError(key, "config: unknown key '" + key + "' (pam-sim --print-config lists every key)");
    }
    if (e->kind == Kind::RealList) {
      if (!value.IsSequence()) fail(key, YAML::Dump(value), "expects a list of numbers, e.g. [-1, 0, 1]");
      std::vector<double> list;
      for (const auto& v : value) {
        Entry probe = *e;
        probe.kind = Kind::Real;
        list.push_back(parse_number(probe, v.IsScalar() ? v.Scalar() : YAML::Dump(v)));
      }
      e->set_list(x, list);
      continue;
    }
    if (!value.IsScalar()) fail(key, YAML::Dump(value), "expects a single value; accepted: " + range_text(*e));
    set_entry(x, *e, value.Scalar());
  }
}

Experiment load(const YAML::Node& root, const std::string& origin) {
  Experiment x;
  if (root.IsNull()) return x;
  if (!root.IsMap()) throw ConfigError("", "config: " + origin + " is not a YAML mapping of keys");
  walk(x, root, "");
  return x;
}

}  // namespace

std::vector<ParamInfo> experiment_schema() {
  const Experiment defaults;
  std::vector<ParamInfo> out;
  for (const auto& e : schema()) out.push_back({e.key, e.get(defaults), e.unit, range_text(e), e.description});
  return out;
}

std::string experiment_yaml(const Experiment& x) {
  std::ostringstream os;
  os << "# pam-ilc experiment: every key with its value. Units in brackets.\n";
  std::vector<std::string> open;  // current section path
  for (const auto& e : schema()) {
    const ParamInfo p{e.key, e.get(x), e.unit, range_text(e), e.description};
    std::vector<std::string> parts;
    std::stringstream ks(p.key);
    for (std::string part; std::getline(ks, part, '.');) parts.push_back(part);
    std::size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common]) ++common;
    open.resize(common);
    for (std::size_t i = common; i + 1 < parts.size(); ++i) {
      os << std::string(2 * i, ' ') << parts[i] << ":\n";
      open.push_back(parts[i]);
    }
    std::string value = p.default_value;
    if (value.empty()) value = "\"\"";
    os << std::string(2 * (parts.size() - 1), ' ') << parts.back() << ": " << value << "  # "
       << (p.unit.empty() ? "" : "[" + p.unit + "] ") << p.description << "; " << p.range << "\n";
  }
  return os.str();
}

std::string default_experiment_yaml() { return experiment_yaml(Experiment{}); }

Experiment load_experiment_file(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError("", "config: cannot read experiment file '" + path + "'");
  } catch (const YAML::Exception& ex) {
    throw ConfigError("", "config: " + path + " is not valid YAML: " + ex.what());
  }
  Experiment x = load(root, path);
  // A relative reference file is relative to the experiment file.
  if (!x.reference.file.empty() && x.reference.file.front() != '/') {
    const auto slash = path.find_last_of('/');
    if (slash != std::string::npos) x.reference.file = path.substr(0, slash + 1) + x.reference.file;
  }
  return x;
}

Experiment load_experiment_string(const std::string& yaml) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& ex) {
    throw ConfigError("", std::string("config: not valid YAML: ") + ex.what());
  }
  return load(root, "the experiment");
}

void set_value(Experiment& e, const std::string& key, const std::string& value) {
  const Entry* entry = find(key);
  if (!entry) throw ConfigError(key, "config: unknown key '" + key + "'");
  set_entry(e, *entry, value);
}

Experiment load_experiment(const std::string& path, const std::vector<std::string>& overrides) {
  Experiment e = path.empty() ? Experiment{} : load_experiment_file(path);
  for (const auto& kv : overrides) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError(kv, "config: --set expects key=value, got '" + kv + "'");
    set_value(e, kv.substr(0, eq), kv.substr(eq + 1));
  }
  validate(e);
  return e;
}

void validate(Experiment& e) {
  auto& a = e.law.adaptive;
  const std::uint64_t n = e.trial.samples();
  if (n < 2 || std::abs(static_cast<double>(n) * e.trial.period - e.trial.duration) > 1e-9 * e.trial.duration)
    fail("trial.duration", fmt(e.trial.duration),
         "must be a whole multiple (at least 2) of trial.period = " + fmt(e.trial.period) + " s");
  if (!(a.w_min < a.w_max)) fail("law.bounds.w_min", fmt(a.w_min), "must be below law.bounds.w_max = " + fmt(a.w_max));
  if (!(a.theta_min < a.theta_max))
    fail("law.bounds.theta_min", fmt(a.theta_min), "must be below law.bounds.theta_max = " + fmt(a.theta_max));
  if (!(e.plant.valves.v_min < e.plant.valves.v_max))
    fail("valves.v_min", fmt(e.plant.valves.v_min), "must be below valves.v_max = " + fmt(e.plant.valves.v_max));
  if (e.plant.pam.u_o < e.plant.valves.v_min || e.plant.pam.u_o > e.plant.valves.v_max)
    fail("valves.u_o", fmt(e.plant.pam.u_o),
         "the preload must lie in [valves.v_min, valves.v_max] = [" + fmt(e.plant.valves.v_min) + ", " +
             fmt(e.plant.valves.v_max) + "] V (it is the safe output)");
  for (int i = 0; i < 2; ++i) {
    const auto& c = a.fuzzy[static_cast<std::size_t>(i)].centres;
    const std::string key = std::string("law.fuzzy.") + (i == 0 ? "x1" : "x2") + ".centres";
    if (c.empty() || c.size() > 64) fail(key, std::to_string(c.size()) + " centres", "needs 1 to 64 centres");
    for (std::size_t j = 1; j < c.size(); ++j)
      if (!(c[j] > c[j - 1])) fail(key, fmt(c[j]), "centres must be strictly increasing");
  }
  if (e.rig.empty() || e.rig.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
                           std::string::npos)
    fail("rig", e.rig, "must be a non-empty name of letters, digits, '-' and '_' (it becomes part of topic names)");
  if (e.reference.kind == "csv" && e.reference.file.empty())
    fail("reference.file", "", "reference.kind is csv, so a trajectory file is required");
  if (e.plant_backend == "gateway") {
    const auto& g = e.gateway;
    if (e.plant_service.clock != "realtime")
      fail("plant.clock", e.plant_service.clock, "plant.backend gateway drives a real rig: it needs plant.clock realtime");
    if (g.angle_direction == 0) fail("gateway.angle_direction", "0", "must be +1 or -1");
    if (!(g.angle_min < g.angle_max))
      fail("gateway.angle_min", fmt(g.angle_min), "must be below gateway.angle_max = " + fmt(g.angle_max));
    if (g.valve_l_register == g.valve_r_register)
      fail("gateway.valve_r_register", std::to_string(g.valve_r_register), "must differ from gateway.valve_l_register");
    for (double v : {e.plant.valves.v_min, e.plant.valves.v_max}) {
      const double counts = g.valve_offset_counts + v * g.valve_counts_per_volt;
      if (counts < 0.0 || counts > 65535.0)
        fail("gateway.valve_counts_per_volt", fmt(g.valve_counts_per_volt),
             "maps " + fmt(v) + " V (valves.v_min/v_max) to " + fmt(counts) + " counts, outside a register's 0..65535");
    }
    if (g.safe_output == "vent" && e.plant.valves.v_min > 0.0)
      fail("gateway.safe_output", "vent", "vents at 0 V, below valves.v_min = " + fmt(e.plant.valves.v_min) + " V");
    if (g.response_timeout >= g.stale_time)
      fail("gateway.response_timeout", fmt(g.response_timeout),
           "must be below gateway.stale_time = " + fmt(g.stale_time) + " s, or a slow reply is never noticed in time");
  }
  const auto& r = a.robust;
  if (r.q_cutoff_hz > 0.0 && r.q_cutoff_hz >= 0.5 / e.trial.period)
    fail("law.robust.q_cutoff_hz", fmt(r.q_cutoff_hz),
         "must be below the Nyquist frequency 1/(2 trial.period) = " + fmt(0.5 / e.trial.period) + " Hz");
  if (r.learn_after >= e.trial.duration)
    fail("law.robust.learn_after", fmt(r.learn_after),
         "must be below trial.duration = " + fmt(e.trial.duration) + " s, or nothing is ever learned");
  // Values the law shares with the trial, the valves and each other.
  a.period = e.trial.period;
  a.u_o = e.plant.pam.u_o;
  e.law.pd.period = e.trial.period;
  e.law.pd.lambda = a.lambda;
  e.law.pd.mu = a.mu;
  if (e.reference.kind == "csv") {
    const auto ref = make_reference(e);
    (void)ref;
  }
}

std::string law_config_hash(const Experiment& e) {
  const bool pd = e.law.kind == math::LawKind::PdIlc;
  std::string text;
  static const Experiment defaults;
  for (const auto& entry : schema()) {
    const std::string& k = entry.key;
    if (entry.hashed_only_if_changed && entry.get(e) == entry.get(defaults)) continue;
    const bool law_key = k.rfind("law.", 0) == 0;
    const bool pd_key = k.rfind("law.pd_ilc.", 0) == 0;
    bool relevant = k == "trial.period" || k == "trial.duration" || k.rfind("reference.", 0) == 0 ||
                    k == "valves.u_o" || k == "valves.alpha_u";
    if (law_key) relevant = k == "law.name" || (pd ? (pd_key || k == "law.lambda" || k == "law.mu") : !pd_key);
    if (k == "reference.file") continue;
    if (relevant) text += k + "=" + entry.get(e) + "\n";
  }
  if (e.reference.kind == "csv") {
    std::ifstream in(e.reference.file, std::ios::binary);
    text += "reference.file.content=" + std::string(std::istreambuf_iterator<char>(in), {}) + "\n";
  }
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::unique_ptr<math::Reference> make_reference(const Experiment& e) {
  if (e.reference.kind == "cosine")
    return std::make_unique<math::CosineReference>(e.reference.amplitude, e.reference.period, e.reference.offset);
  try {
    auto table = io::load_reference_csv(e.reference.file);
    if (table->start_time() > 0.0 || table->end_time() < e.trial.duration - e.trial.period)
      fail("reference.file", e.reference.file,
           "the trajectory covers [" + fmt(table->start_time()) + ", " + fmt(table->end_time()) +
               "] s but the trial needs [0, " + fmt(e.trial.duration - e.trial.period) + "] s");
    return table;
  } catch (const io::CsvError& ex) {
    fail("reference.file", e.reference.file, ex.what());
  }
}

}  // namespace pam::config
