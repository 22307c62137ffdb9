#include "services/plant/gateway_backend.hpp"

#include <chrono>

#include "rig/modbus_driver.hpp"

namespace pam::services {

namespace {
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

GatewayBackend::GatewayBackend(const config::Experiment& e)
    : GatewayBackend(e, std::make_unique<rig::ModbusTcpDriver>(e.gateway)) {}

GatewayBackend::GatewayBackend(const config::Experiment& e, std::unique_ptr<rig::IoDriver> io) : gw_(e, std::move(io)) {}

void GatewayBackend::reset(std::uint64_t, std::uint32_t) { gw_.start_homing(now_s()); }

HomeResult GatewayBackend::home(double now) {
  switch (gw_.home(now)) {
    case rig::HomingState::Ready: return HomeResult::Ready;
    case rig::HomingState::Moving: return HomeResult::Moving;
    case rig::HomingState::Failed: return HomeResult::Failed;
  }
  return HomeResult::Failed;
}

void GatewayBackend::idle(double now) noexcept {
  if (now - last_idle_ < 0.02) return;
  last_idle_ = now;
  gw_.keep_alive(now);
}

void GatewayBackend::apply(double u_l, double u_r, double, std::uint64_t) noexcept { gw_.apply(u_l, u_r, now_s()); }

}  // namespace pam::services
