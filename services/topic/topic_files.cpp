// pam-topic record, info and replay (topic_files.hpp): the DDS side of recording.hpp's MCAP files.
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

int info_main(const std::string& file, bool args_only) {
  try {
    io::McapReader in(file);
    std::map<uint16_t, uint64_t> counts;
    uint64_t first = 0, last = 0, n = 0;
    while (auto m = in.next()) {
      ++counts[m->channel_id];
      if (n++ == 0) first = m->log_time;
      last = m->log_time;
    }
    const auto meta = in.metadata().find("pam-ilc");
    if (args_only) {
      if (meta != in.metadata().end() && meta->second.count("args"))
        std::printf("%s\n", meta->second.at("args").c_str());
      return 0;
    }
    std::printf("%s: %llu messages over %.1f s%s\n", file.c_str(), static_cast<unsigned long long>(n),
                n ? static_cast<double>(last - first) * 1e-9 : 0.0, in.truncated() ? " (cut short: no summary)" : "");
    std::printf("%-48s %-32s %9s\n", "channel", "schema", "messages");
    for (const auto& [id, c] : in.channels())
      std::printf("%-48s %-32s %9llu\n", c.topic.c_str(), c.schema_id ? in.schemas().at(c.schema_id).name.c_str() : "-",
                  static_cast<unsigned long long>(counts[id]));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pam-topic: %s\n", e.what());
    return 1;
  }
}

int recover_main(const std::string& file, const std::string& out_file) {
  try {
    // Never over the recording itself, nor over another file: what is there stays.
    if (std::filesystem::exists(out_file))
      throw std::runtime_error(out_file + " exists: name another file with --out (or remove it)");
    io::McapReader in(file);
    io::McapWriter out(out_file);
    std::map<uint16_t, uint16_t> schema_ids, channel_ids;  // the recording's -> the new file's
    auto channel = [&](uint16_t id) {
      if (const auto it = channel_ids.find(id); it != channel_ids.end()) return it->second;
      const io::McapReader::Channel& c = in.channels().at(id);
      uint16_t schema = 0;
      if (c.schema_id != 0 && !schema_ids.count(c.schema_id)) {
        const io::McapReader::Schema& sc = in.schemas().at(c.schema_id);
        schema_ids[c.schema_id] = out.add_schema(sc.name, sc.encoding, sc.data);
      }
      if (c.schema_id != 0) schema = schema_ids.at(c.schema_id);
      return channel_ids[id] = out.add_channel(schema, c.topic, c.message_encoding, c.metadata);
    };
    uint64_t n = 0;
    while (auto m = in.next()) {
      out.write(channel(m->channel_id), m->log_time, m->publish_time, m->data.data(), m->data.size());
      ++n;
    }
    for (const auto& [id, c] : in.channels()) channel(id);  // the channels without messages too
    for (const auto& [name, map] : in.metadata()) out.add_metadata(name, map);
    out.close();
    std::printf("pamctl record --recover: %llu messages of %zu channels from %s (%s) into %s, with its summary\n",
                static_cast<unsigned long long>(n), channel_ids.size(), file.c_str(),
                in.truncated() ? "cut short: read up to its last whole chunk" : "it was whole", out_file.c_str());
    return n > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pam-topic: %s\n", e.what());
    return 1;
  }
}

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
