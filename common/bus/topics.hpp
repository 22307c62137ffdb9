// Topic names: pam/<rig>/<what>. The rig's name is in the topic name, not in a key: a topic per rig,
// and the per-sample types stay plain and unkeyed. Each topic's row of the table
// (common/bus/topic_table.hpp) by a function of its own: topic::plant_state() the row, which
// DdsContext's reader() and writer() take; topic::plant_state(rig) its name.
#pragma once

#include <string>

#include "bus/topic_table.hpp"

namespace pam::bus::topic {

#define PAM_TOPIC(fn, what)                       \
  inline const TopicRow& fn() {                   \
    static const TopicRow& row = topic_row(what); \
    return row;                                   \
  }                                               \
  inline std::string fn(const std::string& rig) { return fn().name(rig); }

PAM_TOPIC(plant_state, "plant/state")
PAM_TOPIC(plant_loop_state, "plant/loop_state")
PAM_TOPIC(valve_command, "valve/command")
PAM_TOPIC(trial_command, "trial/command")
PAM_TOPIC(trial_status, "trial/status")
PAM_TOPIC(trial_loop_status, "trial/loop_status")  // the same statuses, for the controller alone
PAM_TOPIC(telemetry, "controller/telemetry")
PAM_TOPIC(telemetry_sample, "controller/telemetry_sample")  // the same rows one sample per message, flat
PAM_TOPIC(metrics, "controller/metrics")
PAM_TOPIC(memory_request, "memory/request")
PAM_TOPIC(memory_reply, "memory/reply")
PAM_TOPIC(memory_upload, "memory/upload")
PAM_TOPIC(memory_download, "memory/download")
PAM_TOPIC(memory_status, "memory/status")
PAM_TOPIC(health, "health")
PAM_TOPIC(operator_command, "operator/command")

#undef PAM_TOPIC

}  // namespace pam::bus::topic
