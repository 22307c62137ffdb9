// What the services say to each other, as the domain sees it: plain C++ (no DDS, no generated
// types). services/common/wire.{hpp,cpp} is the one place that maps these to and from the IDL.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "sim/sim_runner.hpp"

namespace pam::services {

// One sample of pam/<rig>/controller/telemetry.
struct TelemetrySample {
  std::uint32_t iteration = 0;
  std::uint64_t sample = 0;
  sim::TraceSample row{};
  double rho = 0.0;      // rho_k(t) (27); 0 when the law has none
  double varrho = 0.0;   // varrho_k(t) (28); 0 when the law has none
  bool fault = false;    // the input was not finite
  bool clipped = false;  // a valve was clamped
};

// pam/<rig>/controller/telemetry: up to kTelemetryRows consecutive samples of one iteration
// (TELEMETRY_ROWS of pam_telemetry.idl; wire.cpp checks that they agree).
constexpr std::size_t kTelemetryRows = 100;
struct TelemetryBatch {
  std::uint32_t iteration = 0;
  std::size_t count = 0;  // rows[0, count) hold samples
  std::array<TelemetrySample, kTelemetryRows> rows{};
};

// pam/<rig>/plant/loop_state and plant/state: one sample of the joint.
struct PlantSample {
  std::uint32_t iteration = 0;
  std::uint64_t sample = 0;
  double t = 0.0;           // [s] the sample's time in its iteration
  double x1 = 0.0;          // [rad]
  double x2 = 0.0;          // [rad/s]
  std::uint32_t flags = 0;  // StateFlag bits (wire_enums.hpp)
};

// pam/<rig>/valve/command: the controller's answer to one sample.
struct ValveCommandView {
  std::uint64_t session = 0;  // the request id of the start of this iteration
  std::uint32_t iteration = 0;
  std::uint64_t sample = 0;
  double u = 0.0, u_l = 0.0, u_r = 0.0;  // the law's input (1) and the two valves [V]
};

// pam/<rig>/trial/command.
struct TrialRequest {
  std::uint64_t request_id = 0;
  std::uint32_t action = 0;  // TRIAL_* (TrialAction)
  std::uint32_t iteration = 0;
  std::uint64_t seed = 0;
};

// pam/<rig>/operator/command.
struct OperatorRequest {
  std::uint64_t request_id = 0;
  std::uint32_t action = 0;  // OPERATOR_* (OperatorAction)
};

// pam/<rig>/trial/status.
struct PlantView {
  std::uint32_t state = 0;  // PLANT_* of pam_trial.idl (PlantMode)
  std::uint32_t iteration = 0;
  std::uint64_t samples_done = 0, samples_total = 0;
  std::uint64_t late = 0, dropped = 0, safe_events = 0, clipped = 0;
  std::uint32_t safe_reason = 0;  // SAFE_* (SafeReason)
  std::uint64_t request_id = 0;   // the command this status answers
};

// pam/<rig>/memory/status.
struct StoreView {
  std::string database;
  std::uint32_t lineages = 0;
  std::uint64_t lineage_id = 0;
  std::uint32_t latest_iteration = 0;  // the latest committed iteration of that lineage
  std::uint64_t latest_bytes = 0, commits = 0, rejected_chunks = 0;
  std::uint64_t latest_checksum = 0;
  std::uint32_t quarantined = 0;  // iterations found damaged and moved out of their lineage
};

// One message on pam/<rig>/health.
struct HealthView {
  std::string service;
  std::uint32_t pid = 0;
  std::uint32_t kind = 0;  // HEALTH_* of pam_health.idl (HealthKind)
  std::uint32_t iteration = 0;
  std::string message;
};

// pam/<rig>/memory/request: what a controller asks of pam-memory.
struct MemoryRequestView {
  std::uint64_t request_id = 0;
  std::uint32_t kind = 0;  // MEM_* of pam_memory.idl (MemoryRequestKind); another number is answered with an error
  std::string law, config_hash;    // Open
  std::uint32_t width = 0;         // Open: the profile's doubles per sample
  std::uint64_t samples = 0;       // Open
  std::uint64_t lineage_id = 0;    // Load, LoadLatest, Commit
  std::uint32_t iteration = 0;     // Load, Commit
  std::uint64_t transfer_id = 0;   // Commit: the upload
  std::uint64_t checksum = 0;      // Commit: of the whole profile
  std::string former_config_hash;  // Open: the same experiment's hash by the former formula (empty: none)
};

// pam-memory's answer to a request (pam/<rig>/memory/reply without its request id).
struct Reply {
  bool ok = false;
  std::string error;
  std::uint64_t lineage_id = 0;
  std::uint32_t iteration = 0;
  std::uint64_t transfer_id = 0;
  std::uint64_t checksum = 0;
  bool fatal = false;  // retrying cannot help (the disk is full)
};

}  // namespace pam::services
