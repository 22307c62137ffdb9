// The rig emulator's Modbus TCP server (libmodbus), bound to 127.0.0.1 only: one thread, a select
// loop that serves every connected client and, between requests, runs the emulated joint in
// real time (EmulatorCore::advance) and appends the valve record to its file. The transport
// faults (dropout, delay, disconnect) happen here; the others in the core.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "rig/emulator.hpp"

namespace pam::rig {

struct ServerOptions {
  int port = 1502;
  std::string record_file;     // CSV of every setpoint the valves received; empty = none
  double duration = 0.0;       // [s] stop after this long; 0 = until stopped
  std::string fault_at;        // "NAME@SECONDS[:ARG]": inject a fault this long after the first write
  int control_register = 100;  // the fault code and argument (EmulatorOptions::control_register)
};

// Runs until `stop` or the duration; returns the process exit code. Throws std::runtime_error
// when it cannot listen.
int serve(EmulatorCore& core, const ServerOptions& o, const std::atomic<bool>& stop);

// A Modbus client that sets the emulator's fault through its control register (for tests and
// operators trying the gateway). Returns 0 on success, prints the error otherwise.
int inject_fault(const std::string& host, int port, int control_register, EmuFault f, int arg);

}  // namespace pam::rig
