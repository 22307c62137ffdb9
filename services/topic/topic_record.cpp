// pamctl record: the rig's topics into an MCAP file (recording.hpp's Recording).
#include "services/topic/topic_files.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>
#include "io/mcap_reader.hpp"
#include "io/mcap_writer.hpp"
#include "services/common/service_main.hpp"
#include "services/topic/recording.hpp"
#include "services/topic/topic_dds.hpp"

namespace pam::services::topic {

namespace {
// The keystore (PAM_KEYSTORE or the default one) holds this identity's key.
bool has_identity(const std::string& name) {
  std::error_code ec;
  return std::filesystem::exists(bus::default_keystore() + "/identities/" + name + "/key.pem", ec);
}
}  // namespace

int record_main(const std::string& rig, const std::string& out_file, bool all, double seconds,
                const std::vector<std::string>& until_files, const std::string& run_args, int domain, bool wait_for_run,
                const std::atomic<bool>& stop) {
  try {
    Discovery discovery;
    bus::DdsOptions o;
    o.domain = domain >= 0 ? domain : bus::default_domain();
    // The recorder identity (the plant's commands are no dashboard's to read); where the keystore
    // has none (a dashboard host's export without --with-recorder), the dashboard's, without them.
    o.security = bus::tool_security(all || has_identity("recorder") ? "recorder" : "dashboard");
    o.listener = &discovery;
    bus::DdsContext ctx(o, "pam-topic record");
    WakeOnStop wake_on_stop(ctx);  // a stop wakes ctx.wait() at once
    Recording rec(out_file, rig, run_args);
    struct Sub {
      uint16_t channel;
      RawReader reader;
    };
    std::vector<Sub> subs;
    // What came on every reader, into the file, logged at `now`.
    auto drain_all = [&](uint64_t now) {
      for (auto& s : subs)
        s.reader.drain([&](const uint8_t* d, std::size_t n, uint64_t src) { rec.write(s.channel, now, src, d, n); });
    };
    auto subscribe = [&](const TopicInfo& t) {
      RawReader r;
      const std::string topic = "pam/" + rig + "/" + t.what;
      try {
        with_type(t.type, [&](auto p) { r = raw_reader<decltype(p)>(ctx, topic, t.profile); });
      } catch (const bus::DdsError& e) {
        std::fprintf(stderr, "pam-topic: cannot read %s with the identity '%s' (%s)\n", topic.c_str(),
                     o.security.identity.c_str(), e.what());
        return false;
      }
      subs.push_back({rec.channel(t), r});
      return true;
    };
    // --wait-for-run (pamctl up --record): controller/telemetry last, once the per-sample writers of
    // plant and controller are matched; the controller waits for that reader (--wait-readers 2), so
    // the run starts with the recorder matched and the first iteration is recorded whole.
    auto topics = recorded_topics(all);
    if (o.security.enabled && o.security.identity == "dashboard") {
      std::string left;
      for (const auto& t : topics)
        if (!t.dashboard) left += (left.empty() ? "" : ", ") + t.what;
      topics.erase(std::remove_if(topics.begin(), topics.end(), [](const TopicInfo& t) { return !t.dashboard; }),
                   topics.end());
      if (!left.empty())
        std::fprintf(stderr,
                     "pam-topic: the dashboard identity may not read %s: not recorded (no recorder identity in %s)\n",
                     left.c_str(), o.security.keystore.c_str());
    }
    for (const auto& t : topics)
      if (!(wait_for_run && t.what == "controller/telemetry") && !subscribe(t)) return 2;
    std::fprintf(stderr, "pam-topic: recording %zu topics of pam/%s/ on domain %d into %s\n", topics.size(),
                 rig.c_str(), o.domain, out_file.c_str());
    const bool reads_commands =
        std::any_of(topics.begin(), topics.end(), [](const TopicInfo& t) { return t.what == "valve/command"; });
    if (wait_for_run) {
      const double t_wait = now_s();
      auto matched = [&](const char* what) {
        std::lock_guard<std::mutex> l(discovery.m);
        return Discovery::count(discovery.writers["pam/" + rig + "/" + what], ctx.participant()->guid().guidPrefix);
      };
      while (!stop && now_s() - t_wait < 60 &&
             (matched("plant/state") == 0 || (reads_commands && matched("valve/command") == 0))) {
        ctx.wait(0.05);
        drain_all(wall_ns());
      }
      const double t1 = now_s();  // the matches of a writer found, a moment to complete
      while (!stop && now_s() - t1 < 0.3) ctx.wait(0.05);
      if (!subscribe(resolve("controller/telemetry", rig)->first)) return 2;
    }
    const double t0 = now_s();
    double until_seen = -1;
    double last_flush = t0;
    while (!stop) {
      ctx.wait(0.05);
      drain_all(wall_ns());
      const double t = now_s();
      if (t - last_flush > 1.0) {
        rec.flush();
        last_flush = t;
      }
      if (seconds > 0 && t - t0 >= seconds) break;
      for (const auto& f : until_files)
        if (until_seen < 0 && std::ifstream(f)) until_seen = t;
      if (until_seen >= 0 && t - until_seen >= 1.0) break;
    }
    drain_all(wall_ns());  // what arrived during the last wait
    rec.close();
    std::fprintf(stderr, "pam-topic: recorded %llu messages into %s\n", static_cast<unsigned long long>(rec.messages()),
                 out_file.c_str());
    return rec.messages() > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pam-topic: %s\n", e.what());
    return 1;
  }
}

}  // namespace pam::services::topic
