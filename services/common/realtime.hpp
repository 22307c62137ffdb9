// Real-time scheduling for the processes of a realtime loop (pam-plant, pam-controller,
// pam-rig-emulator): SCHED_FIFO at plant.realtime_priority, set before any thread is created so
// that Fast DDS's receive threads inherit it. Without the permission (root or CAP_SYS_NICE) the
// process goes on with normal scheduling and says so.
#pragma once

#include <sched.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstring>

namespace pam::services {

inline void apply_realtime_priority(int priority) {
  if (priority <= 0) return;
  sched_param p{};
  p.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &p) != 0)
    spdlog::warn("plant.realtime_priority {}: SCHED_FIFO refused ({}); running with normal scheduling", priority,
                 std::strerror(errno));
  else
    spdlog::info("SCHED_FIFO priority {}", priority);
}

}  // namespace pam::services
