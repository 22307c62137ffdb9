// plant.backend: gateway. pam-plant drives real valves and reads a real angle sensor through
// common/rig's Gateway (Modbus TCP). Realtime only: every tick writes the setpoints of the held
// command and reads the angle; x2 is the alpha-beta estimate (flag STATE_X2_ESTIMATED).
#pragma once

#include <functional>
#include <memory>

#include "rig/gateway.hpp"
#include "services/plant/plant_backend.hpp"

namespace pam::services {

class GatewayBackend final : public PlantBackend {
 public:
  explicit GatewayBackend(const config::Experiment& e);
  // For tests: any driver (the in-process emulator) and clock (seconds, monotonic).
  GatewayBackend(const config::Experiment& e, std::unique_ptr<rig::IoDriver> io, std::function<double()> clock);
  const char* name() const noexcept override { return "gateway"; }
  void open(double now) override;
  void reset(std::uint64_t seed, std::uint32_t iteration) override;
  HomeResult home(double now) override;
  void begin_run(double now) override { gw_.begin_run(now); }
  void idle(double now) noexcept override;
  math::PlantState state() const noexcept override { return gw_.state(); }
  void apply(double u_l, double u_r, double period, std::uint64_t sample) noexcept override;
  void skip(double, double, double, std::uint64_t) noexcept override {}  // the rig moved on; no exchange
  bool outputs_on_arrival() const noexcept override { return true; }
  void output(double u_l, double u_r) noexcept override;
  bool safe_output() noexcept override { return gw_.safe_output(); }
  bool real_rig() const noexcept override { return true; }
  bool state_ok() const noexcept override { return !gw_.faulted(); }
  const std::string* rig_fault() const noexcept override { return gw_.faulted() ? &gw_.fault() : nullptr; }
  void clear_fault(double now) override { gw_.clear_fault(now); }
  bool estimates_velocity() const noexcept override { return true; }
  const rig::Gateway& gateway() const noexcept { return gw_; }

 private:
  rig::Gateway gw_;
  std::function<double()> clock_;
  double last_idle_ = -1.0;
  bool sent_ = false;  // this period's setpoints already went out
};

}  // namespace pam::services
