// pamctl replay: a recording published again, on a domain of its own.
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

int replay_main(const std::string& file, int domain, double rate, int live_domain, double wait_readers,
                const std::atomic<bool>& stop) {
  try {
    // First pass: the channels, checked, and the rig.
    std::map<uint16_t, ReplayChannel> channels;
    std::string rig;
    uint64_t total = 0;
    {
      io::McapReader scan(file);
      while (scan.next()) ++total;
      for (const auto& [id, c] : scan.channels()) {
        ReplayChannel rc;
        const std::string schema = c.schema_id ? scan.schemas().at(c.schema_id).name : "";
        if (auto why = check_channel(c.topic, schema, c.message_encoding, rc)) {
          std::fprintf(stderr, "pam-topic: %s: %s\n", file.c_str(), why->c_str());
          return 2;
        }
        channels[id] = rc;
        rig = c.topic.substr(4, c.topic.find('/', 4) - 4);
      }
    }
    if (channels.empty()) {
      std::fprintf(stderr, "pam-topic: %s has no channel to replay\n", file.c_str());
      return 2;
    }
    // Plain DDS: a replay's participant has no identity to write as the plant or the controller.
    Discovery discovery;
    bus::DdsOptions o;
    o.domain = domain;
    o.security.enabled = false;
    o.listener = &discovery;
    bus::DdsContext ctx(o, "pam-topic replay");
    WakeOnStop wake_on_stop(ctx);
    const double t_disc = now_s();
    while (!stop && now_s() - t_disc < 1.5) ctx.wait(0.1);  // discovery: is a rig there?
    std::size_t foreign = 0;
    {
      std::lock_guard<std::mutex> l(discovery.m);
      for (const auto& [topic, set] : discovery.writers)
        if (topic.rfind("pam/" + rig + "/", 0) == 0)
          foreign += Discovery::count(set, ctx.participant()->guid().guidPrefix);
    }
    if (auto why = replay_domain_refusal(domain, live_domain >= 0 ? std::optional<int>(live_domain) : std::nullopt,
                                         foreign, rig)) {
      std::fprintf(stderr, "pam-topic: refusing to replay: %s\n", why->c_str());
      return 2;
    }
    std::map<uint16_t, RawWriter> writers;
    for (const auto& [id, c] : channels)
      with_type(c.info.type, [&](auto p) { writers[id] = raw_writer<decltype(p)>(ctx, c.topic, c.info.profile); });
    // A reader first (a monitor, a dashboard started for the replay), then a second for the rest
    // of its endpoints to match.
    auto any_reader = [&] {
      for (auto& [id, w] : writers)
        if (w.matched() > 0) return true;
      return false;
    };
    const double t_wait = now_s();
    while (!stop && !any_reader() && now_s() - t_wait < wait_readers) ctx.wait(0.1);
    if (!any_reader())
      std::fprintf(stderr, "pam-topic: no reader on domain %d after %.0f s; replaying anyway\n", domain, wait_readers);
    else {
      const double t1 = now_s();
      while (!stop && now_s() - t1 < 1.0) ctx.wait(0.1);
    }
    std::fprintf(stderr, "pam-topic: replaying %llu messages of %zu topics of pam/%s/ on domain %d (rate %g)\n",
                 static_cast<unsigned long long>(total), writers.size(), rig.c_str(), domain, rate);
    io::McapReader in(file);
    ReplayClock clock(rate);
    const double t0 = now_s();
    uint64_t sent = 0, refused = 0;
    while (!stop) {
      const auto m = in.next();
      if (!m) break;
      const double due = clock.due(m->log_time);
      while (!stop && now_s() - t0 < due) {
        const double left = due - (now_s() - t0);
        std::this_thread::sleep_for(std::chrono::duration<double>(left > 0.05 ? 0.05 : left));
      }
      auto w = writers.find(m->channel_id);
      if (w == writers.end()) continue;
      if (w->second.write(m->data.data(), m->data.size()))
        ++sent;
      else
        ++refused;
    }
    for (auto& [id, w] : writers) w.wait_acknowledged(5.0);
    std::fprintf(stderr, "pam-topic: replayed %llu messages in %.1f s%s\n", static_cast<unsigned long long>(sent),
                 now_s() - t0,
                 refused ? (" (" + std::to_string(refused) +
                            " not taken: not a sample of their type, or no reader took them within 10 s)")
                               .c_str()
                         : "");
    if (stop) return 130;
    return refused ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pam-topic: %s\n", e.what());
    return 1;
  }
}

}  // namespace pam::services::topic
