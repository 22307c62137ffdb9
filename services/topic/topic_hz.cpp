// pamctl hz: the rate of one topic, once a second.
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

int hz_main(const LiveOptions& o, const std::string& topic, const std::atomic<bool>& stop) {
  Session s(o.domain);
  int rc = 0;
  auto opened = open_topic(s, topic, o.rig, &rc);
  if (!opened) return rc;
  AnyReader& r = opened->reader;
  const double secs = o.seconds > 0 ? o.seconds : 5.0;
  // The rate from the writers' sequence numbers: every sample published counts, also those the
  // reader's history overwrote before this loop took them (a per-sample topic at 5 kHz).
  RateMeter meter(2.0);
  double next = 1.0;
  std::uint64_t counted = 0;
  while (!stop && s.elapsed() < secs) {
    s.ctx.wait(0.01);
    const double now = s.elapsed();
    r.drain(nullptr);
    const std::uint64_t published = r.published();
    meter.add(now, published - counted);
    counted = published;
    if (now >= next) {
      const std::size_t writers = r.writers();
      std::printf("%s: %.1f Hz (%llu samples)%s\n", opened->full.c_str(), meter.rate(now),
                  static_cast<unsigned long long>(meter.total()),
                  writers == 0 ? (" - no writer of it on domain " + std::to_string(s.domain) +
                                  " (is the rig running? pamctl topics lists what is there)")
                                     .c_str()
                               : "");
      if (std::fflush(stdout) != 0) break;  // the output is gone
      next += 1.0;
    }
  }
  return meter.total() > 0 ? 0 : 1;
}

}  // namespace pam::services::topic
