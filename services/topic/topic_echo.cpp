// pamctl echo: the samples of one topic as JSON lines.
#include "services/topic/topic_live.hpp"

#include <algorithm>
#include <cstdio>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>
#include "bus/dds_context.hpp"
#include "services/common/service_main.hpp"
#include "services/topic/topic_dds.hpp"
#include "services/topic/topic_session.hpp"
#include "services/topic/topic_tool.hpp"
#include "util/clock.hpp"

namespace pam::services::topic {

int echo_main(const LiveOptions& o, const std::string& topic, long count, double timeout,
              const std::atomic<bool>& stop) {
  Session s(o.domain);
  int rc = 0;
  auto opened = open_topic(s, topic, o.rig, &rc);
  if (!opened) return rc;
  AnyReader& r = opened->reader;
  const std::string& where = opened->where;
  const double secs = o.seconds;
  long got = 0;
  bool said = false;
  while (!stop && (secs == 0 || s.elapsed() < secs) && (count == 0 || got < count)) {
    if (got == 0 && timeout > 0 && s.elapsed() >= timeout) {
      std::fprintf(stderr, "pam-topic: nothing on %s within %g s (%zu writers matched)\n", where.c_str(), timeout,
                   r.writers());
      return 1;
    }
    if (!said && s.elapsed() > 0.5 && r.writers() == 0) {
      std::fprintf(stderr, "pam-topic: waiting for a writer of %s ...\n", where.c_str());
      said = true;
    }
    s.ctx.wait(0.1);
    r.drain([&](const std::string& json) {
      if (count != 0 && got >= count) return;
      std::printf("%s\n", json.c_str());
      ++got;
    });
    if (std::fflush(stdout) != 0) break;  // the output is gone (a closed pipe: SIGPIPE is ignored)
  }
  return got > 0 ? 0 : 1;
}

}  // namespace pam::services::topic
