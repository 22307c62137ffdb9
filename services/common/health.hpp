// Publishes this service's health: alive once a second, events and faults when they happen.
#pragma once

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <string>

#include "dds/dds_context.hpp"
#include "dds/topics.hpp"
#include "pam_healthPubSubTypes.h"
#include "services/common/health_sink.hpp"
#include "services/common/wire.hpp"
#include "services/common/wire_enums.hpp"

namespace pam::services {

class HealthPublisher final : public HealthSink {
 public:
  HealthPublisher(bus::DdsContext& ctx, const std::string& rig, std::string service)
      : writer_(ctx.writer<msg::HealthPubSubType>(bus::topic::health(rig), "request")), service_(std::move(service)) {}

  // Alive message if a second has passed since the last one.
  void tick(std::uint32_t iteration) override {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::seconds(1)) return;
    last_ = now;
    send(HealthKind::Alive, iteration, "alive");
  }
  void event(std::uint32_t iteration, const std::string& text) override {
    spdlog::info("{}", text);
    send(HealthKind::Event, iteration, text);
  }
  void fault(std::uint32_t iteration, const std::string& text) override {
    spdlog::warn("{}", text);
    send(HealthKind::Fault, iteration, text);
  }

 private:
  void send(HealthKind kind, std::uint32_t iteration, const std::string& text) {
    writer_.write(wire::to_wire(HealthView{service_, static_cast<std::uint32_t>(getpid()), to_wire(kind), iteration, text}));
  }
  bus::Writer<msg::Health> writer_;
  std::string service_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace pam::services
