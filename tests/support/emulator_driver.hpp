// An IoDriver that talks to the rig emulator's core in the same process, on a clock the test
// drives: the gateway's logic tested against the emulated rig without sockets or wall time.
#pragma once

#include <cstdint>
#include <string>

#include "rig/emulator.hpp"
#include "rig/io_driver.hpp"
#include "rig/register_codec.hpp"

namespace pam::test {

class EmulatorDriver final : public rig::IoDriver {
 public:
  EmulatorDriver(rig::EmulatorCore& core, const config::GatewaySpec& g, const double& clock)
      : core_(core), g_(g), clock_(clock) {}
  void open(const rig::ModuleSafety& safety) override {
    std::uint16_t r[3];
    const int n = rig::angle_register_count(rig::angle_encoding(g_));
    if (!core_.read_input(g_.angle_register, r, n))
      throw rig::RigError("illegal data address: check gateway.angle_register");
    if (!core_.read_holding(g_.valve_l_register, r, 1) || !core_.read_holding(g_.valve_r_register, r, 1))
      throw rig::RigError("illegal data address: check gateway.valve_l_register and gateway.valve_r_register");
    const std::string err = rig::apply_module_safety(
        safety,
        [this](int a, std::uint16_t v, std::string& e) {
          if (core_.write_holding(a, &v, 1, clock_)) return true;
          e = "illegal data address";
          return false;
        },
        [this](int a, std::uint16_t& v, std::string& e) {
          if (core_.read_holding(a, &v, 1)) return true;
          e = "illegal data address";
          return false;
        });
    if (!err.empty()) throw rig::RigError(err);
  }
  rig::Reading read_sensor() noexcept override {
    rig::Reading out;
    ++h_.reads;
    core_.advance(clock_);
    if (core_.fault() == rig::EmuFault::Dropout || core_.fault() == rig::EmuFault::Disconnect) {
      ++h_.read_errors;
      h_.last_error = "timed out";
      return out;
    }
    std::uint16_t r[3] = {0, 0, 0};
    const int n = rig::angle_register_count(rig::angle_encoding(g_));
    core_.read_input(g_.angle_register, r, n);
    const auto d = rig::decode_angle(r, g_);
    out.ok = true;
    out.angle = d.angle;
    out.raw = d.raw;
    if (g_.sequence_register >= 0) {
      std::uint16_t s = 0;
      core_.read_input(g_.sequence_register, &s, 1);
      out.sequence = s;
    }
    return out;
  }
  bool write_valves(std::uint16_t left, std::uint16_t right) noexcept override {
    ++h_.writes;
    if (core_.fault() == rig::EmuFault::Dropout || core_.fault() == rig::EmuFault::Disconnect) {
      ++h_.write_errors;
      return false;
    }
    return core_.write_holding(g_.valve_l_register, &left, 1, clock_) &&
           core_.write_holding(g_.valve_r_register, &right, 1, clock_);
  }
  void close() noexcept override {}
  const rig::IoHealth& health() const noexcept override { return h_; }
  std::string describe() const override { return "in-process emulator"; }

 private:
  rig::EmulatorCore& core_;
  config::GatewaySpec g_;
  const double& clock_;
  rig::IoHealth h_;
};

}  // namespace pam::test
