// Cross-key validation of an experiment and the reference it describes.
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <utility>

#include "config/experiment_config.hpp"
#include "config/law_config.hpp"
#include "config/schema.hpp"
#include "io/reference_csv.hpp"
#include "math/law_factory.hpp"
#include "util/cpu_list.hpp"

namespace pam::config {

using namespace schema_detail;

namespace {

// This machine's memory in bytes and where the figure comes from: the physical RAM, or the
// cgroup's memory.max when that is smaller (a container).
std::pair<double, std::string> machine_memory() {
  double bytes = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  std::string what = "RAM";
  std::ifstream cg("/sys/fs/cgroup/memory.max");
  std::string v;
  if (cg >> v && v != "max") {
    char* end = nullptr;
    const double c = std::strtod(v.c_str(), &end);
    if (end && *end == '\0' && c > 0 && (!(bytes > 0) || c < bytes)) bytes = c, what = "memory (cgroup memory.max)";
  }
  if (!(bytes > 0)) bytes = 8.0 * 1024 * 1024 * 1024, what = "memory (unknown: 8 GiB assumed)";
  return {bytes, what};
}

// The estimate for a sample count (a double: it may be beyond any integer type) and a width.
MemoryEstimate estimate(double samples, int width, std::uint32_t iterations) {
  MemoryEstimate m;
  m.samples = samples <= static_cast<double>(kMaxSamples) ? static_cast<std::uint64_t>(samples) : kMaxSamples;
  m.width = width;
  m.profile_bytes = samples * width * static_cast<double>(sizeof(double));
  // The summary rows: the controller's and pam-sim's lists of IterationMetrics (pam-sim's results
  // beside), the monitor's two maps of them; kRowBytes per iteration each, generously.
  const double rows = static_cast<double>(iterations) * static_cast<double>(kRowBytes);
  m.controller_bytes = 3 * m.profile_bytes + rows;
  m.memory_bytes = 3 * m.profile_bytes;
  m.sim_bytes = 2 * m.profile_bytes + 2 * rows;
  m.total_bytes = m.controller_bytes + m.memory_bytes + 2 * rows;  // + the monitor's rows
  const auto [machine, what] = machine_memory();
  m.limit_bytes = machine / 2;
  m.limit_source = "half of this machine's " + format_bytes(machine) + " of " + what;
  return m;
}

int law_width(const Experiment& e) {
  try {
    return math::make_law(e.law)->profile_width();
  } catch (const std::exception& ex) {
    fail("law.name", math::law_name(e.law.kind), std::string("the law cannot be made: ") + ex.what());
  }
}

// Refuses a trial whose sample count does not fit (checked before it is computed) or whose
// memory estimate is above the limit.
void check_size(const Experiment& e) {
  const double samples = e.trial.duration / e.trial.period;
  const MemoryEstimate m = estimate(samples, law_width(e), e.trial.iterations);
  const std::string need = "the experiment would need about " + format_bytes(m.total_bytes) +
                           " of memory (a profile of " + fmt(samples) + " samples x " + std::to_string(m.width) +
                           " values = " + format_bytes(m.profile_bytes) +
                           "; pam-controller and pam-memory hold 3 profiles each), and the limit is " +
                           format_bytes(m.limit_bytes) + " (" + m.limit_source + ")";
  if (!(samples <= static_cast<double>(kMaxSamples)))
    fail("trial.duration", fmt(e.trial.duration),
         "gives " + fmt(samples) + " samples of trial.period = " + fmt(e.trial.period) +
             " s, above the most an iteration may have, " + std::to_string(kMaxSamples) + "; " + need);
  if (m.total_bytes > m.limit_bytes)
    fail("trial.duration", fmt(e.trial.duration),
         "too big: " + need + "; shorten trial.duration, lengthen trial.period or use fewer fuzzy sets");
}

// plant.backend gateway (issue 24): the module's own watchdog and safe values, the plant's watchdog
// bound and DDS Security, which real valves need.
void check_gateway_safety(const Experiment& e) {
  const auto& g = e.gateway;
  const double bound = PlantServiceSpec::gateway_bound(e.trial.period);
  const double deadline = e.plant_service.watchdog_deadline(e.trial.period);
  if (deadline > bound + 1e-12)
    fail("plant.watchdog", fmt(deadline),
         "real valves (plant.backend gateway) may run at most " + fmt(bound) +
             " s without a valid command (0.1 s, or 5 periods of trial.period when longer)");
  if (g.module_watchdog > 0.0) {
    if (g.module_watchdog_register < 0)
      fail(
          "gateway.module_watchdog_register", "-1",
          "must name the I/O module's watchdog-time register while gateway.module_watchdog = " +
              fmt(g.module_watchdog) +
              " s (WAGO 750-352: 4096 with gateway.module_watchdog_unit 0.1; Beckhoff BK9000: 4384 with 0.001; see the "
              "module's manual), or set gateway.module_watchdog: 0 if the module has none (common/rig/README.md, "
              "\"The module's own watchdog\")");
    const double min = std::max(0.05, 4.0 * e.trial.period);
    if (g.module_watchdog < min - 1e-12)
      fail("gateway.module_watchdog", fmt(g.module_watchdog),
           "must be at least " + fmt(min) +
               " s (0.05 s and 4 periods of trial.period: pam-plant writes every period "
               "while moving and every 20 ms between iterations), or 0 if the module has none");
    const double counts = g.module_watchdog / g.module_watchdog_unit;
    if (std::abs(counts - std::round(counts)) > 1e-6 * std::max(1.0, counts) || std::round(counts) < 1 ||
        std::round(counts) > 65535)
      fail("gateway.module_watchdog", fmt(g.module_watchdog),
           "must be a whole number (1 to 65535) of gateway.module_watchdog_unit = " + fmt(g.module_watchdog_unit) +
               " s (" + fmt(counts) + " counts)");
  }
  // No two of the module's registers the gateway writes may be the same one.
  const std::pair<const char*, int> regs[] = {
      {"gateway.valve_l_register", g.valve_l_register},
      {"gateway.valve_r_register", g.valve_r_register},
      {"gateway.module_watchdog_register", g.module_watchdog > 0.0 ? g.module_watchdog_register : -1},
      {"gateway.safe_l_register", g.safe_l_register},
      {"gateway.safe_r_register", g.safe_r_register}};
  for (std::size_t i = 0; i < std::size(regs); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (regs[i].second >= 0 && regs[i].second == regs[j].second)
        fail(regs[i].first, std::to_string(regs[i].second), std::string("is also ") + regs[j].first);
  if (!e.security_enabled && !g.allow_unsecured)
    fail("security.enabled", "false",
         "plant.backend gateway drives real valves: without DDS Security any host that reaches the DDS ports can "
         "command them; set security.enabled: true, or gateway.allow_unsecured: true on a closed network (or for "
         "discovery servers, which need security off on Fast DDS 2.9.1)");
}

}  // namespace

std::string format_bytes(double b) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (b >= 1024.0 && u < 6) b /= 1024.0, ++u;
  char buf[64];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", b, units[u]);
  return buf;
}

std::string MemoryEstimate::text() const {
  return "memory estimate: a profile of " + std::to_string(samples) + " samples x " + std::to_string(width) +
         " values = " + format_bytes(profile_bytes) + "; pam-controller ~" + format_bytes(controller_bytes) +
         ", pam-memory ~" + format_bytes(memory_bytes) + ", pam-sim ~" + format_bytes(sim_bytes) +
         "; the services on one host ~" + format_bytes(total_bytes) + " (limit " + format_bytes(limit_bytes) + ": " +
         limit_source + ")";
}

MemoryEstimate memory_estimate(const Experiment& e) {
  return estimate(static_cast<double>(e.trial.samples()), law_width(e), e.trial.iterations);
}

void validate(Experiment& e) {
  auto& a = e.law.adaptive;
  for (int i = 0; i < 2; ++i) {
    const auto& c = a.fuzzy[static_cast<std::size_t>(i)].centres;
    const std::string key = std::string("law.fuzzy.") + (i == 0 ? "x1" : "x2") + ".centres";
    if (c.empty() || c.size() > 64) fail(key, std::to_string(c.size()) + " centres", "needs 1 to 64 centres");
    for (std::size_t j = 1; j < c.size(); ++j)
      if (!(c[j] > c[j - 1])) fail(key, fmt(c[j]), "centres must be strictly increasing");
  }
  // The sample count, before samples() computes it (the law's width needs the centres checked).
  if (!(e.trial.duration / e.trial.period <= static_cast<double>(kMaxSamples))) check_size(e);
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
  if (e.rig.size() > 64)
    fail("rig", e.rig.substr(0, 20) + "...", "at most 64 characters (it becomes part of topic names)");
  // [A-Za-z0-9_]+: topic names pam/<rig>/... that every DDS vendor and ROS 2 accept (Cyclone DDS
  // refuses a '-'). A lineage stored under a former name with '-' is still found (MemoryServer::open).
  if (e.rig.empty() ||
      e.rig.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") != std::string::npos) {
    std::string hint = e.rig;
    for (char& c : hint)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    fail("rig", e.rig,
         "must be a non-empty name of letters, digits and '_' (it becomes part of topic names, and DDS vendors such as "
         "Cyclone DDS and ROS 2 refuse '-' there)" +
             (hint.empty()
                  ? std::string()
                  : ", e.g. '" + hint + "' (a lineage learned under '" + e.rig + "' is found under the new name)"));
  }
  try {
    (void)util::parse_cpu_list(e.plant_service.realtime_cpus, 4096);
  } catch (const std::invalid_argument& err) {
    fail("plant.realtime_cpus", e.plant_service.realtime_cpus, err.what());
  }
  if (e.controller_service.realtime_cpus != "plant") {
    try {
      (void)util::parse_cpu_list(e.controller_service.realtime_cpus, 4096);
    } catch (const std::invalid_argument& err) {
      fail("controller.realtime_cpus", e.controller_service.realtime_cpus,
           std::string(err.what()) + "; or plant, as plant.realtime_cpus");
    }
  }
  if (e.reference.kind == "csv" && e.reference.file.empty())
    fail("reference.file", "", "reference.kind is csv, so a trajectory file is required");
  if (e.plant_backend == "gateway") {
    const auto& g = e.gateway;
    if (!e.plant_service.realtime())
      fail("plant.clock", e.plant_service.clock,
           "plant.backend gateway drives a real rig: it needs plant.clock realtime");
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
    check_gateway_safety(e);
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
  // Each law's own cross-key checks, then the values it shares with the trial, the valves and the
  // other laws' keys (its row in keys_law.cpp's law table): every law's, as every law's keys are set.
  for (const LawConfig& law : law_configs())
    if (law.check) law.check(e);
  for (const LawConfig& law : law_configs())
    if (law.share) law.share(e);
  // Last, when every key is known good: refuse what cannot fit in memory before anything allocates.
  check_size(e);
  if (e.reference.kind == "csv") {
    const auto ref = make_reference(e);
    (void)ref;
  }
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
