// The domain's names for the wire's enumerations (pam_trial.idl, pam_health.idl), and the one
// place that maps between them and names them for people (logs, the live page, pamctl). Plain
// C++: no DDS, no generated types; the numbers are the IDL's constants, checked against them at
// compile time in services/common/wire.cpp.
#pragma once

#include <cstdint>
#include <optional>

namespace pam::services {

// PLANT_* of pam_trial.idl.
enum class PlantMode : std::uint32_t { Idle = 0, Running = 1, Done = 2, Safe = 3, Finished = 4, Homing = 5 };
// SAFE_* of pam_trial.idl.
enum class SafeReason : std::uint32_t {
  None = 0,
  Watchdog = 1,
  StateFault = 2,
  Aborted = 3,
  RigFault = 4,
  ProcessLost = 5
};
// A reason that stays until an operator clears it (pamctl clear-fault): RigFault, ProcessLost.
constexpr bool latches(SafeReason r) noexcept { return r == SafeReason::RigFault || r == SafeReason::ProcessLost; }
constexpr bool latched_reason(std::uint32_t wire) noexcept { return wire == 4 || wire == 5; }
// HEALTH_* of pam_health.idl.
enum class HealthKind : std::uint32_t { Alive = 0, Event = 1, Fault = 2 };
// STATE_* bits of pam_plant.idl (PlantSample::flags).
enum class StateFlag : std::uint32_t { SafeOutput = 1, SensorFault = 2, X2Estimated = 4 };
constexpr std::uint32_t to_wire(StateFlag f) noexcept { return static_cast<std::uint32_t>(f); }
// TRIAL_* of pam_trial.idl: what the controller asks of the plant.
enum class TrialAction : std::uint32_t { Start = 1, Abort = 2, Finish = 3 };
// OPERATOR_* of pam_trial.idl.
enum class OperatorAction : std::uint32_t { ClearFault = 1 };
// MEM_* of pam_memory.idl: what a controller asks of pam-memory.
enum class MemoryRequestKind : std::uint32_t { Open = 1, LoadLatest = 2, Load = 3, Commit = 4 };

constexpr std::uint32_t to_wire(PlantMode m) noexcept { return static_cast<std::uint32_t>(m); }
constexpr std::uint32_t to_wire(TrialAction a) noexcept { return static_cast<std::uint32_t>(a); }
constexpr std::uint32_t to_wire(OperatorAction a) noexcept { return static_cast<std::uint32_t>(a); }
constexpr std::uint32_t to_wire(MemoryRequestKind k) noexcept { return static_cast<std::uint32_t>(k); }
constexpr std::uint32_t to_wire(SafeReason r) noexcept { return static_cast<std::uint32_t>(r); }
constexpr std::uint32_t to_wire(HealthKind k) noexcept { return static_cast<std::uint32_t>(k); }
// Nothing for a number this release does not know (a newer peer): the caller says so.
std::optional<PlantMode> plant_mode_from_wire(std::uint32_t v) noexcept;
std::optional<SafeReason> safe_reason_from_wire(std::uint32_t v) noexcept;

// "idle", "running", ... ; "unknown" for a number this release does not know.
const char* plant_state_name(std::uint32_t state) noexcept;
// "none", "watchdog", "state fault", "aborted", "rig fault", "plant process lost"; "unknown" otherwise.
const char* safe_reason_name(std::uint32_t reason) noexcept;
// "alive", "event", "fault"; "unknown" otherwise.
const char* health_kind_name(std::uint32_t kind) noexcept;

}  // namespace pam::services
