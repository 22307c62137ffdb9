#include "services/common/wire_enums.hpp"

namespace pam::services {

std::optional<PlantMode> plant_mode_from_wire(std::uint32_t v) noexcept {
  if (v > to_wire(PlantMode::Homing)) return std::nullopt;
  return static_cast<PlantMode>(v);
}

std::optional<SafeReason> safe_reason_from_wire(std::uint32_t v) noexcept {
  if (v > to_wire(SafeReason::ProcessLost)) return std::nullopt;
  return static_cast<SafeReason>(v);
}

const char* plant_state_name(std::uint32_t state) noexcept {
  const auto m = plant_mode_from_wire(state);
  if (!m) return "unknown";
  switch (*m) {
    case PlantMode::Idle: return "idle";
    case PlantMode::Running: return "running";
    case PlantMode::Done: return "done";
    case PlantMode::Safe: return "safe";
    case PlantMode::Finished: return "finished";
    case PlantMode::Homing: return "homing";
  }
  return "unknown";
}

const char* safe_reason_name(std::uint32_t reason) noexcept {
  const auto r = safe_reason_from_wire(reason);
  if (!r) return "unknown";
  switch (*r) {
    case SafeReason::None: return "none";
    case SafeReason::Watchdog: return "watchdog";
    case SafeReason::StateFault: return "state fault";
    case SafeReason::Aborted: return "aborted";
    case SafeReason::RigFault: return "rig fault";
    case SafeReason::ProcessLost: return "plant process lost";
  }
  return "unknown";
}

const char* health_kind_name(std::uint32_t kind) noexcept {
  switch (kind) {
    case 0: return "alive";
    case 1: return "event";
    case 2: return "fault";
    default: return "unknown";
  }
}

}  // namespace pam::services
