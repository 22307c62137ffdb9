// Publishes this service's health: alive once a second, events and faults when they happen; and,
// from the same tick() of the main loop, the heartbeat for systemd and pamctl (Liveness).
#pragma once

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <string>

#include "bus/dds_context.hpp"
#include "bus/topics.hpp"
#include "pam_healthPubSubTypes.h"
#include "services/common/health_sink.hpp"
#include "services/common/liveness.hpp"
#include "services/common/wire.hpp"
#include "services/common/wire_enums.hpp"

namespace pam::services {

class HealthPublisher final : public HealthSink {
 public:
  // `run_dir`: where the heartbeat file SERVICE.alive goes (empty: none).
  HealthPublisher(bus::DdsContext& ctx, const std::string& rig, std::string service, const std::string& run_dir = "")
      : writer_(ctx.writer<msg::HealthPubSubType>(bus::topic::health(), rig)),
        service_(std::move(service)),
        liveness_(run_dir.empty() ? std::string() : run_dir + "/" + service_ + ".alive") {}

  // Start-up is over: systemd's READY=1, and the first heartbeat.
  void ready() { liveness_.ready(); }

  // The main loop's heartbeat; an alive message if a second has passed since the last one.
  void tick(std::uint32_t iteration) override {
    liveness_.beat();
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::seconds(1)) return;
    last_ = now;
    send(HealthKind::Alive, iteration, "alive");
  }
  void event(std::uint32_t iteration, const std::string& text) override {
    liveness_.beat();
    spdlog::info("{}", text);
    send(HealthKind::Event, iteration, text);
  }
  void fault(std::uint32_t iteration, const std::string& text) override {
    liveness_.beat();  // a retry loop that reports is making progress
    spdlog::warn("{}", text);
    send(HealthKind::Fault, iteration, text);
  }

 private:
  void send(HealthKind kind, std::uint32_t iteration, const std::string& text) {
    writer_.write(
        wire::to_wire(HealthView{service_, static_cast<std::uint32_t>(getpid()), to_wire(kind), iteration, text}));
  }
  bus::Writer<msg::Health> writer_;
  std::string service_;
  Liveness liveness_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace pam::services
