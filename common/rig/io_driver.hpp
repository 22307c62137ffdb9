// What the gateway needs from the rig's I/O: open, read the angle sensor, write the two valve
// setpoints, close, health. The first driver speaks Modbus TCP (modbus_driver.hpp); a test
// driver talks to the rig emulator in-process.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "rig/module_safety.hpp"
#include "rig/sensor_guard.hpp"

namespace pam::rig {

// A start-up error the operator must fix (unreachable device, wrong register map, wrong scaling):
// the message says what was tried and which key to check.
class RigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct IoHealth {
  std::uint64_t reads = 0, read_errors = 0;
  std::uint64_t writes = 0, write_errors = 0;
  std::uint64_t reconnects = 0;
  std::string last_error;
};

class IoDriver {
 public:
  virtual ~IoDriver() = default;
  // Connects, checks the register map, writes the module's watchdog and safe values and reads them
  // back (module_safety.hpp); throws RigError naming the register and the key. A driver that
  // reconnects writes and checks them again first (a module that rebooted is at its factory setting).
  virtual void open(const ModuleSafety& safety) = 0;
  // One sensor read; r.ok false on a failed request (the error is in health().last_error).
  virtual Reading read_sensor() noexcept = 0;
  // Both setpoints in one request (counts, already scaled and clamped). False on a failed request.
  virtual bool write_valves(std::uint16_t left, std::uint16_t right) noexcept = 0;
  virtual void close() noexcept = 0;
  virtual const IoHealth& health() const noexcept = 0;
  virtual std::string describe() const = 0;  // "modbus-tcp 127.0.0.1:1502 unit 1"
};

}  // namespace pam::rig
