// plant.backend gateway's cross-key checks (its row in keys_plant.cpp's backend table): a real rig
// needs the realtime clock, a register map that makes sense, the module's own watchdog and safe
// values, the plant's watchdog bound and DDS Security.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <utility>

#include "config/backend_config.hpp"
#include "config/schema.hpp"

namespace pam::config {

using namespace schema_detail;

namespace {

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
  if (!e.security.enabled && !g.allow_unsecured)
    fail("security.enabled", "false",
         "plant.backend gateway drives real valves: without DDS Security any host that reaches the DDS ports can "
         "command them; set security.enabled: true, or gateway.allow_unsecured: true on a closed network (or for "
         "discovery servers, which need security off on Fast DDS 2.9.1)");
}

}  // namespace

void check_gateway(const Experiment& e) {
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

}  // namespace pam::config
