#pragma once
// pam-topic's commands on a live rig (topic_app.cpp parses their options; one file each:
// topic_list.cpp, topic_echo.cpp, topic_hz.cpp): every topic of a rig, the
// samples of one as JSON lines, and its rate. Each has a participant of its own, with the dashboard
// identity when DDS Security is on (PAM_SECURITY, PAM_KEYSTORE, PAM_DDS_IDENTITY). `stop` ends them
// (SIGINT, SIGTERM: service_main's stop handling, which also wakes their waits); echo and hz end when
// their output is gone. Exit codes as pam-topic's: 0, 1 (nothing came, a failure), 2 (usage).
#include <atomic>
#include <string>

namespace pam::services::topic {

struct LiveOptions {
  std::string rig = "sim_rig";
  int domain = -1;     // -1: $PAM_DDS_DOMAIN or 0
  double seconds = 0;  // 0: the command's default (list 2, hz 5, echo never)
};

int list_main(const LiveOptions& o, const std::atomic<bool>& stop);
// `count` 0: no limit; `timeout` > 0: exit 1 when no sample came within it.
int echo_main(const LiveOptions& o, const std::string& topic, long count, double timeout,
              const std::atomic<bool>& stop);
int hz_main(const LiveOptions& o, const std::string& topic, const std::atomic<bool>& stop);

}  // namespace pam::services::topic
