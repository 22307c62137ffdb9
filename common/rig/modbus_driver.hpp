// The Modbus TCP driver (libmodbus): the valves' setpoints in holding registers (function 16,
// one request for both when they are adjacent), the angle and the optional sequence counter in
// input registers (function 4). After a failed request the connection is re-opened at the next
// one (bounded by the timeouts), so a module that reboots comes back without a restart; its watchdog
// and safe values are then written and checked again before anything else goes out.
#pragma once

#include <memory>

#include "config/specs.hpp"
#include "rig/io_driver.hpp"
#include "rig/register_codec.hpp"

struct _modbus;

namespace pam::rig {

class ModbusTcpDriver final : public IoDriver {
 public:
  explicit ModbusTcpDriver(const config::GatewaySpec& g);
  ~ModbusTcpDriver() override;
  void open(const ModuleSafety& safety) override;
  Reading read_sensor() noexcept override;
  bool write_valves(std::uint16_t left, std::uint16_t right) noexcept override;
  void close() noexcept override;
  const IoHealth& health() const noexcept override { return health_; }
  std::string describe() const override;

 private:
  bool connect() noexcept;
  std::string configure_module();  // empty, or what failed
  void failed(const char* what) noexcept;
  config::GatewaySpec g_;
  AngleEncoding enc_;
  ModuleSafety safety_;
  _modbus* ctx_ = nullptr;
  bool connected_ = false;
  IoHealth health_;
};

}  // namespace pam::rig
