#include "services/plant/gateway_backend.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "rig/modbus_driver.hpp"
#include "util/clock.hpp"

namespace pam::services {

namespace {
double now_s() { return util::monotonic_seconds(); }
}  // namespace

GatewayBackend::GatewayBackend(const config::Experiment& e)
    : GatewayBackend(e, std::make_unique<rig::ModbusTcpDriver>(e.gateway), now_s) {}

GatewayBackend::GatewayBackend(const config::Experiment& e, std::unique_ptr<rig::IoDriver> io,
                               std::function<double()> clock)
    : gw_(rig::gateway_setup(e), std::move(io), clock), clock_(std::move(clock)) {}

void GatewayBackend::open(double now) {
  gw_.open(now);
  for (const std::string& w : gw_.warnings()) spdlog::warn("{}", w);
  for (const rig::ModuleRegister& r : gw_.module_settings().writes)
    spdlog::info("I/O module: holding register {} ({}): {} written and read back", r.address, r.key, r.what);
  spdlog::info("gateway open: first angle {:.6f} rad", gw_.state().x1);
}

void GatewayBackend::reset(std::uint64_t, std::uint32_t) {
  sent_ = false;
  gw_.start_homing(clock_());
}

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

void GatewayBackend::apply(double u_l, double u_r, double, std::uint64_t) noexcept {
  const double now = clock_();
  if (!sent_) gw_.output(u_l, u_r, now);  // the command came late (or not): the held one, now
  sent_ = false;
  gw_.measure(now);
}

void GatewayBackend::output(double u_l, double u_r) noexcept {
  gw_.output(u_l, u_r, clock_());
  sent_ = true;
}

}  // namespace pam::services
