#include "bus/topic_table.hpp"

#include <stdexcept>

namespace pam::bus {

const std::vector<TopicRow>& topic_table() {
  static const std::vector<TopicRow> rows = [] {
    const std::vector<std::string> dash = {"dashboard"};
    std::vector<TopicRow> t = {
        // The controller's states, and the same states for dashboards (the plant writes that copy
        // only while a reader is there): a dashboard never holds the key of what the controller acts on.
        {"plant/loop_state",
         "pam::msg::PlantState",
         "pam_plant.idl",
         "per_sample",
         {"plant"},
         {"controller"},
         "",
         false},
        {"plant/state", "pam::msg::PlantState", "pam_plant.idl", "per_sample", {"plant"}, {}, "", true},
        {"valve/command",
         "pam::msg::ValveCommand",
         "pam_plant.idl",
         "per_sample",
         {"controller"},
         {"plant"},
         "",
         false,
         true},
        {"trial/command",
         "pam::msg::TrialCommand",
         "pam_trial.idl",
         "request",
         {"controller"},
         {"plant"},
         "",
         false,
         true},
        // The plant's statuses for the controller, and the same statuses for everyone else (monitor,
        // operator, dashboards): the controller acts on them (a "safe" one reruns an iteration), so
        // only the plant and the controller hold that topic's key.
        {"trial/loop_status",
         "pam::msg::TrialStatus",
         "pam_trial.idl",
         "latched",
         {"plant"},
         {"controller"},
         "",
         false},
        {"trial/status",
         "pam::msg::TrialStatus",
         "pam_trial.idl",
         "latched",
         {"plant"},
         {"monitor", "operator"},
         "",
         true},
        {"operator/command",
         "pam::msg::OperatorCommand",
         "pam_trial.idl",
         "request",
         {"operator"},
         {"plant"},
         "",
         false,
         true},
        {"controller/telemetry",
         "pam::msg::ControllerTelemetry",
         "pam_telemetry.idl",
         "telemetry",
         {"controller"},
         {"monitor"},
         "",
         true},
        // The same rows one sample per message, flat, for generic dashboards.
        {"controller/telemetry_sample",
         "pam::msg::TelemetrySample",
         "pam_telemetry.idl",
         "telemetry",
         {"controller"},
         {},
         "",
         true},
        {"controller/metrics",
         "pam::msg::IterationSummary",
         "pam_telemetry.idl",
         "latched",
         {"controller"},
         {"monitor"},
         "",
         true},
        {"memory/status", "pam::msg::StoreStatus", "pam_memory.idl", "latched", {"memory"}, {"monitor"}, "", true},
        {"health",
         "pam::msg::Health",
         "pam_health.idl",
         "request",
         {"plant", "controller", "memory"},
         {"monitor"},
         "",
         true},
        {"memory/request",
         "pam::msg::MemoryRequest",
         "pam_memory.idl",
         "request",
         {"controller"},
         {"memory"},
         "",
         false},
        {"memory/reply", "pam::msg::MemoryReply", "pam_memory.idl", "request", {"memory"}, {"controller"}, "", false},
        {"memory/upload",
         "pam::msg::ProfileChunk",
         "pam_memory.idl",
         "chunks",
         {"controller"},
         {"memory"},
         "transfer",
         false},
        {"memory/download",
         "pam::msg::ProfileChunk",
         "pam_memory.idl",
         "chunks",
         {"memory"},
         {"controller"},
         "transfer",
         false},
    };
    for (auto& r : t) {
      if (r.dashboard) r.readers.push_back("dashboard");
      if (r.dashboard) r.recorded = true;
      // Every payload encrypted per writer as well (pam-keys's rules): Fast DDS 2.9.1 takes an
      // unprotected RTPS message as a plain one, only an unprotected payload is refused.
      r.data_protection = "ENCRYPT";
    }
    return t;
  }();
  return rows;
}

const TopicRow& topic_row(const std::string& what) {
  for (const auto& r : topic_table())
    if (r.what == what) return r;
  throw std::out_of_range("no pam-ilc topic '" + what + "' (common/bus/topic_table.cpp)");
}

}  // namespace pam::bus
