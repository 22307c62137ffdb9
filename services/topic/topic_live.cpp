// pam-topic list, echo and hz (topic_live.hpp): the rig's topics from the DDS domain, through the
// catalogue, readers and rate meter of pam_topic_tool and topic_dds.hpp.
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
#include "services/topic/topic_tool.hpp"
#include "util/clock.hpp"

namespace pam::services::topic {
namespace {

// One participant (the dashboard identity when security is on) that sees discovery.
struct Session {
  explicit Session(int want_domain) : opts(options(want_domain, &discovery)), ctx(opts, "pam-topic") {}
  static bus::DdsOptions options(int want_domain, Discovery* listener) {
    bus::DdsOptions o;
    o.domain = want_domain >= 0 ? want_domain : bus::default_domain();
    o.security = bus::tool_security("dashboard");
    o.listener = listener;
    return o;
  }
  double elapsed() const { return util::monotonic_seconds() - t0; }
  Discovery discovery;
  bus::DdsOptions opts;
  bus::DdsContext ctx;
  WakeOnStop wake_on_stop{ctx};  // a stop wakes ctx.wait() at once
  const int domain = opts.domain;
  const bool secured = opts.security.enabled;
  const double t0 = util::monotonic_seconds();
};

// The reader of one topic, or the exit code with what went wrong said on stderr.
struct Opened {
  std::string full;
  AnyReader reader;
  std::string where;  // what a silent topic waits for, in words
};
std::optional<Opened> open_topic(Session& s, const std::string& name, const std::string& rig, int* rc) {
  const auto t = resolve(name, rig);
  if (!t) {
    std::fprintf(stderr, "pam-topic: '%s' is not a pam-ilc topic (pam-topic list shows them)\n", name.c_str());
    *rc = 2;
    return std::nullopt;
  }
  Opened out;
  out.full = t->second;
  try {
    out.reader = reader_for(s.ctx, t->first, t->second);
  } catch (const bus::DdsError& e) {
    std::fprintf(stderr, "pam-topic: cannot read %s with the identity '%s' (%s)\n", t->second.c_str(),
                 s.opts.security.identity.c_str(), e.what());
    *rc = 2;
    return std::nullopt;
  }
  out.where = t->second + " on domain " + std::to_string(s.domain) + " (rig " + rig + ")";
  return out;
}

}  // namespace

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
