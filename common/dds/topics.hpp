// Topic names: pam/<rig>/<what>. The rig's name is in the topic name, not in a key: a topic per rig,
// and the per-sample types stay plain and unkeyed.
#pragma once

#include <string>

namespace pam::bus::topic {

inline std::string plant_state(const std::string& rig) { return "pam/" + rig + "/plant/state"; }
inline std::string valve_command(const std::string& rig) { return "pam/" + rig + "/valve/command"; }
inline std::string trial_command(const std::string& rig) { return "pam/" + rig + "/trial/command"; }
inline std::string trial_status(const std::string& rig) { return "pam/" + rig + "/trial/status"; }
inline std::string telemetry(const std::string& rig) { return "pam/" + rig + "/controller/telemetry"; }
// The same rows one sample per message, flat (pam::msg::TelemetrySample), for generic dashboards.
inline std::string telemetry_sample(const std::string& rig) { return "pam/" + rig + "/controller/telemetry_sample"; }
inline std::string metrics(const std::string& rig) { return "pam/" + rig + "/controller/metrics"; }
inline std::string memory_request(const std::string& rig) { return "pam/" + rig + "/memory/request"; }
inline std::string memory_reply(const std::string& rig) { return "pam/" + rig + "/memory/reply"; }
inline std::string memory_upload(const std::string& rig) { return "pam/" + rig + "/memory/upload"; }
inline std::string memory_download(const std::string& rig) { return "pam/" + rig + "/memory/download"; }
inline std::string memory_status(const std::string& rig) { return "pam/" + rig + "/memory/status"; }
inline std::string health(const std::string& rig) { return "pam/" + rig + "/health"; }
inline std::string operator_command(const std::string& rig) { return "pam/" + rig + "/operator/command"; }

}  // namespace pam::bus::topic
