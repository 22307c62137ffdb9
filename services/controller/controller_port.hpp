// What the controller's protocol needs of the world, apart from DDS: send and take what goes over
// its topics (as the domain's types: services/common/domain.hpp), wait for something to arrive, a
// clock, a stop request, health. pam-controller's app puts DDS behind it (controller_app.cpp, the
// messages through services/common/wire); the unit tests put a fake plant and a fake memory.
#pragma once

#include <cstddef>
#include <cstdint>

#include "math/metrics.hpp"
#include "services/common/domain.hpp"
#include "services/common/health_sink.hpp"
#include "services/common/profile_assembly.hpp"

namespace pam::services {

class ControllerPort {
 public:
  virtual ~ControllerPort() = default;
  virtual void send(const TrialRequest& r) = 0;  // pam/<rig>/trial/command
  // pam/<rig>/valve/command, from the per-sample path: written without allocating.
  virtual void send(const ValveCommandView& c) = 0;
  // pam/<rig>/controller/telemetry, from the per-sample path (once per batch): without allocating.
  virtual void send(const TelemetryBatch& b) = 0;
  // pam/<rig>/controller/telemetry_sample (the same sample, flat), from the per-sample path.
  virtual void send(const TelemetrySample& s) = 0;
  virtual void send(const math::IterationMetrics& m) = 0;  // pam/<rig>/controller/metrics
  virtual void send(const MemoryRequestView& r) = 0;       // pam/<rig>/memory/request
  // pam/<rig>/memory/upload. False when the writer cannot take it now (its history is full).
  virtual bool send(const Chunk& c) = 0;
  // True once memory acknowledged every chunk sent, false after `timeout` seconds.
  virtual bool upload_acknowledged(double timeout) = 0;
  virtual bool take(PlantView& status) = 0;                        // pam/<rig>/trial/loop_status
  virtual bool take(std::uint64_t& request_id, Reply& reply) = 0;  // pam/<rig>/memory/reply
  // pam/<rig>/memory/download: a view valid until the next take of a chunk.
  virtual bool take(Chunk& c) = 0;
  // Until something arrives on a topic taken here, or `seconds` pass.
  virtual void wait(double seconds) = 0;
  virtual void sleep(double seconds) = 0;
  // Monotonic seconds.
  virtual double now() = 0;
  // SIGINT/SIGTERM: the protocol ends at its next wait.
  virtual bool stop_requested() = 0;
  // Readers matched on the telemetry topic (a monitor that starts with us).
  virtual std::size_t telemetry_readers() = 0;
  // Whether one of those readers is of the participant named so (pam-monitor), and their names.
  virtual bool telemetry_reader_of(const std::string& participant) = 0;
  virtual std::string telemetry_reader_names() = 0;
  // Readers matched on telemetry_sample: the flat samples are written only while there are some.
  virtual std::size_t telemetry_sample_readers() = 0;
  // Readers matched on memory/upload (pam-memory's, and any other: each one must acknowledge).
  virtual std::size_t upload_readers() = 0;
  virtual HealthSink& health() = 0;
};

}  // namespace pam::services
