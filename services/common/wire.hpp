// The one wire adapter: the domain's types (services/common/domain.hpp, math::IterationMetrics,
// Chunk) to and from the IDL's (idl/*.idl), both directions, in one place. Dashboards compiled
// against the IDL read what these functions write. No DDS entities: the generated plain types only.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "math/metrics.hpp"
#include "pam_health.h"
#include "pam_memory.h"
#include "pam_plant.h"
#include "pam_telemetry.h"
#include "pam_trial.h"
#include "services/common/domain.hpp"
#include "services/common/profile_assembly.hpp"

namespace pam::services::wire {

// pam/<rig>/controller/telemetry: one row.
void to_wire(const TelemetrySample& s, msg::TelemetryRow& out) noexcept;
TelemetrySample from_wire(std::uint32_t iteration, const msg::TelemetryRow& r) noexcept;
// A whole batch into a message the caller keeps (its count rows; at most TELEMETRY_ROWS).
void to_wire(const TelemetryBatch& b, msg::ControllerTelemetry& out) noexcept;
// Each row of a batch, in order: at most TELEMETRY_ROWS, whatever its count says.
void for_each_sample(const msg::ControllerTelemetry& t, const std::function<void(const TelemetrySample&)>& fn);
// pam/<rig>/controller/telemetry_sample: the same sample, flat.
// Into a message the caller keeps: fastddsgen 2.x's message constructors allocate (they register
// the TypeObjects each time), which the controller's per-sample path must not do.
void to_flat(const TelemetrySample& s, msg::TelemetrySample& out) noexcept;
TelemetrySample from_flat(const msg::TelemetrySample& f) noexcept;

// pam/<rig>/controller/metrics. The iteration travels in the message.
msg::IterationSummary to_wire(const math::IterationMetrics& m) noexcept;
math::IterationMetrics from_wire(const msg::IterationSummary& m) noexcept;

// pam/<rig>/plant/loop_state and plant/state; pam/<rig>/valve/command. Into messages the caller
// keeps (the per-sample paths: see to_flat), and back.
void to_wire(const PlantSample& s, msg::PlantState& out) noexcept;
PlantSample from_wire(const msg::PlantState& m) noexcept;
void to_wire(const ValveCommandView& c, msg::ValveCommand& out) noexcept;
ValveCommandView from_wire(const msg::ValveCommand& m) noexcept;

// pam/<rig>/trial/command and operator/command.
msg::TrialCommand to_wire(const TrialRequest& r) noexcept;
TrialRequest from_wire(const msg::TrialCommand& m) noexcept;
msg::OperatorCommand to_wire(const OperatorRequest& r) noexcept;
OperatorRequest from_wire(const msg::OperatorCommand& m) noexcept;

// pam/<rig>/trial/status.
msg::TrialStatus to_wire(const PlantView& v) noexcept;
PlantView from_wire(const msg::TrialStatus& s) noexcept;

// pam/<rig>/memory/status (the database's name is cut to the IDL's 255 characters).
msg::StoreStatus to_wire(const StoreView& v);
StoreView from_wire(const msg::StoreStatus& s);

// pam/<rig>/health (the message is cut to 255 characters).
msg::Health to_wire(const HealthView& v);
HealthView from_wire(const msg::Health& h);

// pam/<rig>/memory/reply (the error is cut to 255 characters).
msg::MemoryReply to_wire(std::uint64_t request_id, const Reply& r);
Reply from_wire(const msg::MemoryReply& m);  // (its request id: m.request_id())

// pam/<rig>/memory/request (the strings are cut to the IDL's bounds: law 64, the hashes 32).
msg::MemoryRequest to_wire(const MemoryRequestView& r);
MemoryRequestView from_wire(const msg::MemoryRequest& m);

// pam/<rig>/memory/upload and download: a view into the message (valid while it lives).
Chunk view(const msg::ProfileChunk& c) noexcept;
// A chunk into a message the caller keeps (its `count` doubles copied; at most CHUNK_DOUBLES).
void to_wire(const Chunk& c, msg::ProfileChunk& out) noexcept;
// How many chunks a profile of `size` doubles takes (at least one): services::chunk_count.
std::size_t chunk_count(std::size_t size) noexcept;
// Chunk i of a profile (services::chunk_of) into a message.
void fill_chunk(msg::ProfileChunk& c, std::uint64_t lineage_id, std::uint32_t iteration, std::uint64_t transfer_id,
                const std::vector<double>& data, std::size_t i);
// services::send_profile with each chunk in a message (for a writer of msg::ProfileChunk).
bool send_profile(const std::function<bool(const msg::ProfileChunk&)>& write, const std::function<void()>& pause,
                  std::uint64_t lineage_id, std::uint32_t iteration, std::uint64_t transfer_id,
                  const std::vector<double>& data);

}  // namespace pam::services::wire
