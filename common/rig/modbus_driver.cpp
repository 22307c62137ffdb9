#include "rig/modbus_driver.hpp"

#include <modbus/modbus.h>

#include <cerrno>
#include <cmath>
#include <string>

namespace pam::rig {

namespace {
void set_timeout(modbus_t* ctx, double s, bool response) {
  const auto sec = static_cast<std::uint32_t>(s);
  const auto usec = static_cast<std::uint32_t>(std::lround((s - sec) * 1e6));
  if (response)
    modbus_set_response_timeout(ctx, sec, usec);
  else
    modbus_set_byte_timeout(ctx, sec, usec);
}
}  // namespace

ModbusTcpDriver::ModbusTcpDriver(const config::GatewaySpec& g) : g_(g), enc_(angle_encoding(g)) {}

ModbusTcpDriver::~ModbusTcpDriver() { close(); }

std::string ModbusTcpDriver::describe() const {
  return "modbus-tcp " + g_.host + ":" + std::to_string(g_.port) + " unit " + std::to_string(g_.unit_id);
}

bool ModbusTcpDriver::connect() noexcept {
  if (connected_) return true;
  if (!ctx_) {
    ctx_ = modbus_new_tcp(g_.host.c_str(), g_.port);
    if (!ctx_) {
      health_.last_error = std::string("cannot create a Modbus context: ") + modbus_strerror(errno);
      return false;
    }
    modbus_set_slave(ctx_, g_.unit_id);
    modbus_set_error_recovery(ctx_, MODBUS_ERROR_RECOVERY_NONE);
  }
  // libmodbus connects with the response timeout as its connect timeout: the first connection
  // may take gateway.connect_timeout, a reconnection while running only a response time-out.
  set_timeout(ctx_, health_.reconnects == 0 ? g_.connect_timeout : g_.response_timeout, true);
  const int rc = modbus_connect(ctx_);
  set_timeout(ctx_, g_.response_timeout, true);
  set_timeout(ctx_, g_.response_timeout, false);
  if (rc != 0) {
    health_.last_error = std::string("cannot connect: ") + modbus_strerror(errno);
    return false;
  }
  connected_ = true;
  if (health_.reconnects > 0) {  // a module that rebooted forgot its watchdog: set it again first
    const std::string err = configure_module();
    if (!err.empty()) {
      health_.last_error = "after reconnecting: " + err;
      modbus_close(ctx_);
      connected_ = false;
      return false;
    }
  }
  return true;
}

std::string ModbusTcpDriver::configure_module() {
  return apply_module_safety(
      safety_,
      [this](int a, std::uint16_t v, std::string& err) {
        if (modbus_write_register(ctx_, a, v) == 1) return true;
        err = modbus_strerror(errno);
        return false;
      },
      [this](int a, std::uint16_t& v, std::string& err) {
        if (modbus_read_registers(ctx_, a, 1, &v) == 1) return true;
        err = modbus_strerror(errno);
        return false;
      });
}

void ModbusTcpDriver::failed(const char* what) noexcept {
  const int err = errno;
  health_.last_error = std::string(what) + ": " + modbus_strerror(err);
  // A time-out or a broken connection: drop it, the next request reconnects. A Modbus exception
  // (the device answered "no") keeps the connection.
  if (err < MODBUS_ENOBASE || err > MODBUS_ENOBASE + 20) {
    modbus_close(ctx_);
    connected_ = false;
    ++health_.reconnects;
  }
}

namespace {
// What to check after a failed request at start-up: a time-out means nobody answers Modbus there.
std::string check(const std::string& keys) {
  if (errno == ETIMEDOUT)
    return "no answer within gateway.response_timeout: check gateway.unit_id, that the device speaks Modbus TCP on "
           "this port, and the timeout";
  return "check " + keys;
}
}  // namespace

void ModbusTcpDriver::open(const ModuleSafety& safety) {
  safety_ = safety;
  const std::string where = describe();
  if (!connect())
    throw RigError("gateway: " + where + ": " + health_.last_error + " (within gateway.connect_timeout " +
                   std::to_string(g_.connect_timeout) +
                   " s); check gateway.host, gateway.port and the module's power and cable");
  // The map: the angle registers must be readable, the valve registers writable and read back.
  const int n = angle_register_count(enc_);
  std::uint16_t regs[2] = {0, 0};
  if (modbus_read_input_registers(ctx_, g_.angle_register, n, regs) != n)
    throw RigError("gateway: " + where + ": reading input register(s) " + std::to_string(g_.angle_register) +
                   (n == 2 ? "-" + std::to_string(g_.angle_register + 1) : "") + " failed: " + modbus_strerror(errno) +
                   "; " + check("gateway.angle_register, gateway.angle_encoding and gateway.unit_id"));
  if (g_.sequence_register >= 0 && modbus_read_input_registers(ctx_, g_.sequence_register, 1, regs) != 1)
    throw RigError("gateway: " + where + ": reading input register " + std::to_string(g_.sequence_register) +
                   " failed: " + modbus_strerror(errno) + "; " +
                   check("gateway.sequence_register (-1 if the module has none)"));
  for (int reg : {g_.valve_l_register, g_.valve_r_register}) {
    std::uint16_t v = 0;
    if (modbus_read_registers(ctx_, reg, 1, &v) != 1)
      throw RigError("gateway: " + where + ": reading holding register " + std::to_string(reg) + " failed: " +
                     modbus_strerror(errno) + "; " + check("gateway.valve_l_register and gateway.valve_r_register"));
  }
  // The module's own watchdog and safe values: written and read back, or nothing runs.
  const std::string err = configure_module();
  if (!err.empty()) throw RigError("gateway: " + where + ": " + err);
}

Reading ModbusTcpDriver::read_sensor() noexcept {
  Reading r;
  ++health_.reads;
  if (!connect()) {
    ++health_.read_errors;
    return r;
  }
  std::uint16_t regs[3] = {0, 0, 0};
  const int n = angle_register_count(enc_);
  // One request when the sequence counter follows the angle, two otherwise.
  const bool joint = g_.sequence_register == g_.angle_register + n;
  const int want = joint ? n + 1 : n;
  if (modbus_read_input_registers(ctx_, g_.angle_register, want, regs) != want) {
    ++health_.read_errors;
    failed("reading the angle");
    return r;
  }
  if (g_.sequence_register >= 0 && !joint) {
    if (modbus_read_input_registers(ctx_, g_.sequence_register, 1, &regs[n]) != 1) {
      ++health_.read_errors;
      failed("reading the sequence counter");
      return r;
    }
  }
  const DecodedAngle d = decode_angle(regs, g_);
  r.ok = true;
  r.angle = d.angle;
  r.raw = d.raw;
  r.sequence = g_.sequence_register >= 0 ? regs[n] : -1;
  return r;
}

bool ModbusTcpDriver::write_valves(std::uint16_t left, std::uint16_t right) noexcept {
  ++health_.writes;
  if (!connect()) {
    ++health_.write_errors;
    return false;
  }
  bool ok;
  if (g_.valve_r_register == g_.valve_l_register + 1) {
    const std::uint16_t v[2] = {left, right};
    ok = modbus_write_registers(ctx_, g_.valve_l_register, 2, v) == 2;
  } else if (g_.valve_l_register == g_.valve_r_register + 1) {
    const std::uint16_t v[2] = {right, left};
    ok = modbus_write_registers(ctx_, g_.valve_r_register, 2, v) == 2;
  } else {
    ok = modbus_write_register(ctx_, g_.valve_l_register, left) == 1 &&
         modbus_write_register(ctx_, g_.valve_r_register, right) == 1;
  }
  if (!ok) {
    ++health_.write_errors;
    failed("writing the valve setpoints");
  }
  return ok;
}

void ModbusTcpDriver::close() noexcept {
  if (ctx_) {
    if (connected_) modbus_close(ctx_);
    modbus_free(ctx_);
    ctx_ = nullptr;
  }
  connected_ = false;
}

}  // namespace pam::rig
