// Publishes this service's health: alive once a second, events and faults when they happen.
#pragma once

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <string>

#include "dds/dds_context.hpp"
#include "dds/topics.hpp"
#include "pam_healthPubSubTypes.h"

namespace pam::services {

class HealthPublisher {
 public:
  HealthPublisher(bus::DdsContext& ctx, const std::string& rig, std::string service)
      : writer_(ctx.writer<msg::HealthPubSubType>(bus::topic::health(rig), "request")), service_(std::move(service)) {}

  // Alive message if a second has passed since the last one.
  void tick(std::uint32_t iteration) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::seconds(1)) return;
    last_ = now;
    send(msg::HEALTH_ALIVE, iteration, "alive");
  }
  void event(std::uint32_t iteration, const std::string& text) {
    spdlog::info("{}", text);
    send(msg::HEALTH_EVENT, iteration, text);
  }
  void fault(std::uint32_t iteration, const std::string& text) {
    spdlog::warn("{}", text);
    send(msg::HEALTH_FAULT, iteration, text);
  }

 private:
  void send(std::uint32_t kind, std::uint32_t iteration, const std::string& text) {
    msg::Health h;
    h.service(service_);
    h.pid(static_cast<std::uint32_t>(getpid()));
    h.kind(kind);
    h.iteration(iteration);
    h.message(text.substr(0, 255));
    writer_.write(h);
  }
  bus::Writer<msg::Health> writer_;
  std::string service_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace pam::services
