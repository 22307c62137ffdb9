#include "rig/module_safety.hpp"

#include <cmath>
#include <cstdio>

#include "rig/register_codec.hpp"

namespace pam::rig {

double safe_volts(const config::GatewaySpec& g, double u_o) noexcept { return g.safe_output == "vent" ? 0.0 : u_o; }

ModuleSafety module_safety(const config::GatewaySpec& g, double u_o) {
  ModuleSafety s;
  char b[200];
  if (g.module_watchdog > 0.0 && g.module_watchdog_register < 0) {  // refused by validation; tests without a map
    s.warnings.push_back("gateway.module_watchdog_register is -1: the module's watchdog is not set");
  } else if (g.module_watchdog > 0.0) {
    const auto counts = static_cast<std::uint16_t>(std::lround(g.module_watchdog / g.module_watchdog_unit));
    std::snprintf(b, sizeof b, "the watchdog time %g s (%u counts of %g s)", g.module_watchdog, counts,
                  g.module_watchdog_unit);
    s.writes.push_back({g.module_watchdog_register, counts, "gateway.module_watchdog_register", b});
  } else {
    s.warnings.push_back(
        "gateway.module_watchdog is 0: the I/O module has no watchdog of its own, so if pam-plant dies "
        "(kill -9, out of memory, a power cut of its host) the valves keep their last setpoints; "
        "common/rig/README.md, \"The module's own watchdog\"");
  }
  const std::uint16_t safe = volts_to_counts(safe_volts(g, u_o), g);
  std::snprintf(b, sizeof b, "the safe value %u counts (%g V, gateway.safe_output %s)", safe, safe_volts(g, u_o),
                g.safe_output.c_str());
  if (g.safe_l_register >= 0)
    s.writes.push_back({g.safe_l_register, safe, "gateway.safe_l_register", std::string("left output: ") + b});
  if (g.safe_r_register >= 0)
    s.writes.push_back({g.safe_r_register, safe, "gateway.safe_r_register", std::string("right output: ") + b});
  if (g.module_watchdog > 0.0 && (g.safe_l_register < 0 || g.safe_r_register < 0))
    s.warnings.push_back(
        std::string("gateway.safe_") + (g.safe_l_register < 0 ? "l" : "r") +
        "_register is -1: the safe values the module's watchdog applies were set with the module's own "
        "tool and are not checked; they must be " +
        b);
  return s;
}

std::string apply_module_safety(const ModuleSafety& s, const WriteRegister& write, const ReadRegister& read) {
  for (const ModuleRegister& r : s.writes) {
    std::string err;
    const std::string where = "holding register " + std::to_string(r.address) + " (" + r.key + ", " + r.what + ")";
    if (!write(r.address, r.value, err))
      return "writing " + where + " failed: " + err + "; check " + r.key + " and that the module has this register";
    std::uint16_t back = 0;
    if (!read(r.address, back, err)) return "reading back " + where + " failed: " + err + "; check " + r.key;
    if (back != r.value)
      return "reading back " + where + " gave " + std::to_string(back) + ", not " + std::to_string(r.value) +
             ": the module did not take it; check " + r.key + " and the module's configuration";
  }
  return {};
}

}  // namespace pam::rig
