// What the controller's protocol needs of the world, apart from DDS: send and take the messages
// of its topics, wait for something to arrive, a clock, a stop request, health. pam-controller's
// app puts DDS behind it (controller_app.cpp); the unit tests put a fake plant and a fake memory.
#pragma once

#include <cstddef>

#include "pam_memory.h"
#include "pam_plant.h"
#include "pam_telemetry.h"
#include "pam_trial.h"
#include "services/common/health_sink.hpp"

namespace pam::services {

class ControllerPort {
 public:
  virtual ~ControllerPort() = default;
  virtual void send(const msg::TrialCommand& m) = 0;  // pam/<rig>/trial/command
  virtual void send(const msg::ValveCommand& m) = 0;  // pam/<rig>/valve/command
  virtual void send(const msg::ControllerTelemetry& m) = 0;
  virtual void send(const msg::TelemetrySample& m) = 0;  // pam/<rig>/controller/telemetry_sample
  virtual void send(const msg::IterationSummary& m) = 0;
  virtual void send(const msg::MemoryRequest& m) = 0;
  // pam/<rig>/memory/upload. False when the writer cannot take it now (its history is full).
  virtual bool send(const msg::ProfileChunk& m) = 0;
  // True once memory acknowledged every chunk sent, false after `timeout` seconds.
  virtual bool upload_acknowledged(double timeout) = 0;
  virtual bool take(msg::TrialStatus& m) = 0;
  virtual bool take(msg::MemoryReply& m) = 0;
  virtual bool take(msg::ProfileChunk& m) = 0;  // pam/<rig>/memory/download
  // Until something arrives on a topic taken here, or `seconds` pass.
  virtual void wait(double seconds) = 0;
  virtual void sleep(double seconds) = 0;
  // Monotonic seconds.
  virtual double now() = 0;
  // SIGINT/SIGTERM: the protocol ends at its next wait.
  virtual bool stop_requested() = 0;
  // Readers matched on the telemetry topic (a monitor that starts with us).
  virtual std::size_t telemetry_readers() = 0;
  // Readers matched on telemetry_sample: the flat samples are written only while there are some.
  virtual std::size_t telemetry_sample_readers() = 0;
  // Readers matched on memory/upload (pam-memory's, and any other: each one must acknowledge).
  virtual std::size_t upload_readers() = 0;
  virtual HealthSink& health() = 0;
};

}  // namespace pam::services
