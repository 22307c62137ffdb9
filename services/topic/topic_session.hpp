#pragma once
// What pam-topic's commands on a live rig share (topic_list.cpp, topic_echo.cpp, topic_hz.cpp): one
// participant that sees discovery, and the reader of one topic by its name.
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
inline std::optional<Opened> open_topic(Session& s, const std::string& name, const std::string& rig, int* rc) {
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

}  // namespace pam::services::topic
