// What the rig's I/O module must hold so that the rig is safe without pam-plant (issue 24): its
// own communication watchdog (no write for gateway.module_watchdog -> outputs to the safe values)
// and the two safe values, both the gateway's one safe output. The plan is the registers and
// values to write; apply_module_safety() writes each and reads it back through any driver's
// register access, so the Modbus driver and the in-process test driver cannot differ. Pure logic.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "config/specs.hpp"

namespace pam::rig {

struct ModuleRegister {
  int address = 0;
  std::uint16_t value = 0;
  std::string key;   // the configuration key that names the register ("gateway.safe_l_register")
  std::string what;  // "the watchdog time 0.2 s (2 counts of 0.1 s)"
};

struct ModuleSafety {
  std::vector<ModuleRegister> writes;  // written, then read back, in this order
  std::vector<std::string> warnings;   // what the configuration leaves unchecked (a module without a watchdog, ...)
};

// The gateway's one safe output in volts: vent 0 V, preload u_o (valves.u_o).
double safe_volts(const config::GatewaySpec& g, double u_o) noexcept;
// From the gateway's settings (validated) and valves.u_o: the watchdog time register (if
// gateway.module_watchdog > 0) and the safe-value registers that are not -1.
ModuleSafety module_safety(const config::GatewaySpec& g, double u_o);

// One register access: true on success, else `error` says why (the driver's or Modbus's words).
using WriteRegister = std::function<bool(int address, std::uint16_t value, std::string& error)>;
using ReadRegister = std::function<bool(int address, std::uint16_t& value, std::string& error)>;
// Writes and reads back every register of the plan. Returns an empty string, or the first failure
// naming the register, the key and what was refused or read back.
std::string apply_module_safety(const ModuleSafety& s, const WriteRegister& write, const ReadRegister& read);

}  // namespace pam::rig
