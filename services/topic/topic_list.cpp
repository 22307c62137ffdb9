// pamctl topics: every topic of a rig with its type, writers, readers and rate.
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

int list_main(const LiveOptions& o, const std::atomic<bool>& stop) {
  Session s(o.domain);
  const double secs = o.seconds > 0 ? o.seconds : 2.0;
  std::vector<std::pair<TopicInfo, AnyReader>> readers;
  std::vector<std::size_t> counts;
  for (const auto& t : catalog()) {
    const std::string full = "pam/" + o.rig + "/" + t.what;
    AnyReader r;
    if (!s.secured || t.dashboard) {
      try {
        r = reader_for(s.ctx, t, full);
      } catch (const bus::DdsError&) {  // not allowed to this identity
      }
    }
    readers.emplace_back(t, r);
    counts.push_back(0);
  }
  while (!stop && s.elapsed() < secs) {
    s.ctx.wait(0.05);
    for (std::size_t i = 0; i < readers.size(); ++i)
      if (readers[i].second.drain) counts[i] += readers[i].second.drain(nullptr);
  }
  const double span = s.elapsed();
  for (std::size_t i = 0; i < readers.size(); ++i)  // every sample published, not only those kept
    if (readers[i].second.published) counts[i] = std::max<std::size_t>(counts[i], readers[i].second.published());
  // What discovery found (others' endpoints: this tool's own readers do not count): the rig's
  // topics that have a writer or a reader, and the other rigs on the domain.
  std::lock_guard<std::mutex> l(s.discovery.m);
  const auto own = s.ctx.participant()->guid().guidPrefix;
  auto present = [&](const std::string& full) {
    return Discovery::count(s.discovery.writers[full], own) + Discovery::count(s.discovery.readers[full], own) > 0;
  };
  std::set<std::string> other_rigs;
  for (const auto* by_topic : {&s.discovery.writers, &s.discovery.readers})
    for (const auto& [topic, guids] : *by_topic) {
      if (topic.rfind("pam/", 0) != 0 || Discovery::count(guids, own) == 0) continue;
      const std::string r = topic.substr(4, topic.find('/', 4) - 4);
      if (r != o.rig) other_rigs.insert(r);
    }
  std::string others;
  for (const auto& r : other_rigs) others += (others.empty() ? "" : ", ") + r;
  std::size_t shown = 0;
  for (std::size_t i = 0; i < readers.size(); ++i) {
    const std::string full = "pam/" + o.rig + "/" + readers[i].first.what;
    if (!present(full)) continue;
    if (shown++ == 0) std::printf("%-40s %-32s %7s %7s %10s\n", "topic", "type", "writers", "readers", "rate [Hz]");
    char rate[32];
    if (readers[i].second.drain)
      std::snprintf(rate, sizeof rate, "%.1f", static_cast<double>(counts[i]) / span);
    else
      std::snprintf(rate, sizeof rate, "%s", "(no read)");
    std::printf("%-40s %-32s %7zu %7zu %10s\n", full.c_str(), readers[i].first.type.c_str(),
                Discovery::count(s.discovery.writers[full], own), Discovery::count(s.discovery.readers[full], own),
                rate);
  }
  if (shown == 0 && others.empty())
    std::printf("pamctl topics: nothing on domain %d\n", s.domain);
  else if (shown == 0)
    std::printf("pamctl topics: nothing of rig %s on domain %d; rigs there: %s (--rig)\n", o.rig.c_str(), s.domain,
                others.c_str());
  else if (!others.empty())
    std::printf("other rigs on domain %d: %s (--rig)\n", s.domain, others.c_str());
  return 0;
}

}  // namespace pam::services::topic
