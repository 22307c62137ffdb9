// pam-topic (run as `pamctl topics|echo|hz|record|replay`): a rig's topics from outside, with the
// dashboard identity when DDS Security is on (PAM_SECURITY, PAM_KEYSTORE, PAM_DDS_IDENTITY).
//   pam-topic list [--rig R] [--seconds 2]          every topic: type, writers, readers, rate
//   pam-topic echo TOPIC [--rig R] [--count N] [--seconds S]   samples as JSON lines
//   pam-topic hz TOPIC [--rig R] [--seconds 5]       the rate, once a second
//   pam-topic record --out FILE [--rig R] [--all] [--seconds S] [--until-file F] [--args TEXT]
//        the monitoring topics (--all: every topic, with the identity 'recorder') into an MCAP file
//   pam-topic replay FILE --domain N [--rate X] [--live-domain D] [--wait S]
//        publishes a recording again, plain DDS (no security), on a domain of its own
//   pam-topic info FILE [--args]                     a recording's channels and counts (or its args)
// TOPIC: pam/<rig>/<what> or <what> (plant/state) with --rig. Exit 0, 1 (nothing came), 2 (usage).
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "dds/dds_context.hpp"
#include "io/mcap_reader.hpp"
#include "pam_healthPubSubTypes.h"
#include "pam_memoryPubSubTypes.h"
#include "pam_plantPubSubTypes.h"
#include "pam_telemetryPubSubTypes.h"
#include "pam_trialPubSubTypes.h"
#include "services/topic/recording.hpp"
#include "services/topic/topic_tool.hpp"
#include "util/clock.hpp"
#include "util/version.hpp"

using namespace pam;
using namespace pam::services::topic;

namespace {

std::atomic<bool> g_stop{false};

// The writers and readers per topic, as discovery reports them (the tool's own are dropped when
// counted: count() takes the participant's GUID prefix).
struct Discovery : bus::fdds::DomainParticipantListener {
  using Guid = eprosima::fastrtps::rtps::GUID_t;
  std::mutex m;
  std::map<std::string, std::set<Guid>> writers, readers;
  void on_publisher_discovery(bus::fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& i) override {
    std::lock_guard<std::mutex> l(m);
    auto& set = writers[i.info.topicName().to_string()];
    if (i.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER)
      set.insert(i.info.guid());
    else if (i.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::REMOVED_WRITER)
      set.erase(i.info.guid());
  }
  void on_subscriber_discovery(bus::fdds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& i) override {
    std::lock_guard<std::mutex> l(m);
    auto& set = readers[i.info.topicName().to_string()];
    if (i.status == eprosima::fastrtps::rtps::ReaderDiscoveryInfo::DISCOVERED_READER)
      set.insert(i.info.guid());
    else if (i.status == eprosima::fastrtps::rtps::ReaderDiscoveryInfo::REMOVED_READER)
      set.erase(i.info.guid());
  }
  static std::size_t count(const std::set<Guid>& s, const eprosima::fastrtps::rtps::GuidPrefix_t& own) {
    std::size_t n = 0;
    for (const auto& g : s) n += g.guidPrefix != own ? 1 : 0;
    return n;
  }
};

// A reader of one topic whose samples go, as JSON, to `sink`; drain() takes what came.
struct AnyReader {
  std::function<std::size_t(const std::function<void(const std::string&)>&)> drain;
};

template <typename PubSub>
AnyReader make_reader(bus::DdsContext& ctx, const std::string& topic, const std::string& profile) {
  auto r = ctx.reader<PubSub>(topic, profile);
  return {[r](const std::function<void(const std::string&)>& sink) mutable {
    typename PubSub::type s;
    std::size_t n = 0;
    while (r.take(s)) {
      ++n;
      if (sink) sink(to_json(s));
    }
    return n;
  }};
}

// chunks are counted, not printed (4096 doubles each).
template <>
AnyReader make_reader<msg::ProfileChunkPubSubType>(bus::DdsContext& ctx, const std::string& topic,
                                                   const std::string& profile) {
  auto r = ctx.reader<msg::ProfileChunkPubSubType>(topic, profile);
  return {[r](const std::function<void(const std::string&)>& sink) mutable {
    msg::ProfileChunk s;
    std::size_t n = 0;
    while (r.take(s)) {
      ++n;
      if (sink) {
        char b[160];
        std::snprintf(
            b, sizeof b,
            "{\"lineage_id\":%llu,\"iteration\":%u,\"transfer_id\":%llu,\"chunk\":%u,\"chunks\":%u,\"count\":%u}",
            static_cast<unsigned long long>(s.lineage_id()), s.iteration(),
            static_cast<unsigned long long>(s.transfer_id()), s.chunk(), s.chunks(), s.count());
        sink(b);
      }
    }
    return n;
  }};
}

// Calls f(P{}) with the PubSubType P of the pam type named `type`.
template <typename F>
void with_type(const std::string& type, F&& f) {
  if (type == "pam::msg::PlantState") return f(msg::PlantStatePubSubType{});
  if (type == "pam::msg::ValveCommand") return f(msg::ValveCommandPubSubType{});
  if (type == "pam::msg::TrialCommand") return f(msg::TrialCommandPubSubType{});
  if (type == "pam::msg::TrialStatus") return f(msg::TrialStatusPubSubType{});
  if (type == "pam::msg::OperatorCommand") return f(msg::OperatorCommandPubSubType{});
  if (type == "pam::msg::ControllerTelemetry") return f(msg::ControllerTelemetryPubSubType{});
  if (type == "pam::msg::TelemetrySample") return f(msg::TelemetrySamplePubSubType{});
  if (type == "pam::msg::IterationSummary") return f(msg::IterationSummaryPubSubType{});
  if (type == "pam::msg::StoreStatus") return f(msg::StoreStatusPubSubType{});
  if (type == "pam::msg::Health") return f(msg::HealthPubSubType{});
  if (type == "pam::msg::MemoryRequest") return f(msg::MemoryRequestPubSubType{});
  if (type == "pam::msg::MemoryReply") return f(msg::MemoryReplyPubSubType{});
  if (type == "pam::msg::ProfileChunk") return f(msg::ProfileChunkPubSubType{});
  throw std::invalid_argument("no pam type " + type);
}

// A keep-all reader whose samples come out as CDR bytes (with the encapsulation header).
struct RawReader {
  // sink(bytes, size, source timestamp in ns); returns how many were taken.
  std::function<std::size_t(const std::function<void(const uint8_t*, std::size_t, uint64_t)>&)> drain;
};

template <typename P>
RawReader raw_reader(bus::DdsContext& ctx, const std::string& topic, const std::string& profile) {
  auto r = ctx.reader<P>(topic, profile, bus::Transport::Profile, bus::History::KeepAll);
  auto type = std::make_shared<P>();
  auto sample = std::make_shared<typename P::type>();
  return {[r, type, sample](const std::function<void(const uint8_t*, std::size_t, uint64_t)>& sink) {
    bus::fdds::SampleInfo info;
    std::size_t n = 0;
    while (r.get()->take_next_sample(sample.get(), &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      eprosima::fastrtps::rtps::SerializedPayload_t p(type->getSerializedSizeProvider(sample.get())());
      if (!type->serialize(sample.get(), &p)) continue;
      sink(p.data, p.length, static_cast<uint64_t>(info.source_timestamp.to_ns()));
      ++n;
    }
    return n;
  }};
}

// A keep-all writer of CDR bytes: write() is false for bytes that are not a sample of the type, or
// when readers did not take it within 10 s.
struct RawWriter {
  std::function<bool(const uint8_t*, std::size_t)> write;
  std::function<std::size_t()> matched;
  std::function<void(double)> wait_acknowledged;
};

template <typename P>
RawWriter raw_writer(bus::DdsContext& ctx, const std::string& topic, const std::string& profile) {
  auto w = ctx.writer<P>(topic, profile, bus::History::KeepAll);
  auto type = std::make_shared<P>();
  auto sample = std::make_shared<typename P::type>();
  RawWriter out;
  out.write = [w, type, sample](const uint8_t* data, std::size_t n) mutable {
    eprosima::fastrtps::rtps::SerializedPayload_t p(static_cast<uint32_t>(n));
    std::memcpy(p.data, data, n);
    p.length = static_cast<uint32_t>(n);
    if (!type->deserialize(&p, sample.get())) return false;
    for (int tries = 0; tries < 10; ++tries)  // each try blocks up to 1 s while readers catch up
      if (w.write(*sample)) return true;
    return false;
  };
  out.matched = [w] { return w.matched(); };
  out.wait_acknowledged = [w](double s) mutable { w.wait_acknowledged(s); };
  return out;
}

AnyReader reader_for(bus::DdsContext& ctx, const TopicInfo& t, const std::string& topic) {
  AnyReader r;
  with_type(t.type, [&](auto p) { r = make_reader<decltype(p)>(ctx, topic, t.profile); });
  return r;
}

double now_s() { return util::monotonic_seconds(); }

uint64_t wall_ns() {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

int record_main(const std::string& rig, const std::string& out_file, bool all, double seconds,
                const std::vector<std::string>& until_files, const std::string& run_args, int domain,
                bool wait_for_run) {
  try {
    Discovery discovery;
    bus::DdsOptions o;
    o.domain = domain >= 0 ? domain : bus::default_domain();
    o.security = bus::tool_security(all ? "recorder" : "dashboard");
    o.listener = &discovery;
    bus::DdsContext ctx(o, "pam-topic record");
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
    const auto topics = recorded_topics(all);
    for (const auto& t : topics)
      if (!(wait_for_run && t.what == "controller/telemetry") && !subscribe(t)) return 2;
    std::fprintf(stderr, "pam-topic: recording %zu topics of pam/%s/ on domain %d into %s\n", topics.size(),
                 rig.c_str(), o.domain, out_file.c_str());
    if (wait_for_run) {
      const double t_wait = now_s();
      auto matched = [&](const char* what) {
        std::lock_guard<std::mutex> l(discovery.m);
        return Discovery::count(discovery.writers["pam/" + rig + "/" + what], ctx.participant()->guid().guidPrefix);
      };
      while (!g_stop && now_s() - t_wait < 60 && (matched("plant/state") == 0 || matched("valve/command") == 0)) {
        ctx.wait(0.05);
        drain_all(wall_ns());
      }
      const double t1 = now_s();  // the matches of a writer found, a moment to complete
      while (!g_stop && now_s() - t1 < 0.3) ctx.wait(0.05);
      if (!subscribe(resolve("controller/telemetry", rig)->first)) return 2;
    }
    const double t0 = now_s();
    double until_seen = -1;
    double last_flush = t0;
    while (!g_stop) {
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

int replay_main(const std::string& file, int domain, double rate, int live_domain, double wait_readers) {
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
    const double t_disc = now_s();
    while (!g_stop && now_s() - t_disc < 1.5) ctx.wait(0.1);  // discovery: is a rig there?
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
    while (!g_stop && !any_reader() && now_s() - t_wait < wait_readers) ctx.wait(0.1);
    if (!any_reader())
      std::fprintf(stderr, "pam-topic: no reader on domain %d after %.0f s; replaying anyway\n", domain, wait_readers);
    else {
      const double t1 = now_s();
      while (!g_stop && now_s() - t1 < 1.0) ctx.wait(0.1);
    }
    std::fprintf(stderr, "pam-topic: replaying %llu messages of %zu topics of pam/%s/ on domain %d (rate %g)\n",
                 static_cast<unsigned long long>(total), writers.size(), rig.c_str(), domain, rate);
    io::McapReader in(file);
    ReplayClock clock(rate);
    const double t0 = now_s();
    uint64_t sent = 0, refused = 0;
    while (!g_stop) {
      const auto m = in.next();
      if (!m) break;
      const double due = clock.due(m->log_time);
      while (!g_stop && now_s() - t0 < due) {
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
    if (g_stop) return 130;
    return refused ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pam-topic: %s\n", e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pam-topic: a rig's DDS topics from outside (pamctl topics | echo | hz | record | replay)"};
  app.set_version_flag("--version", pam::util::version_text("pam-topic"));
  app.require_subcommand(1);
  std::string rig = "sim_rig", name;
  double seconds = 0;
  long count = 0;
  int domain = -1;
  auto* list = app.add_subcommand("list", "every topic of the rig: type, writers, readers, rate");
  auto* echo = app.add_subcommand("echo", "print each sample of TOPIC as a JSON line");
  auto* hz = app.add_subcommand("hz", "print TOPIC's rate once a second");
  auto* record = app.add_subcommand("record", "write the rig's monitoring topics (--all: every topic) to an MCAP file");
  auto* replay = app.add_subcommand("replay", "publish a recording again, on a domain of its own (plain DDS)");
  auto* info = app.add_subcommand("info", "a recording's channels, message counts and how its run was started");
  std::string out_file, run_args, in_file;
  std::vector<std::string> until_files;
  bool all = false, args_only = false, wait_for_run = false;
  double replay_rate = 1.0, wait_readers = 10.0;
  int live_domain = -1;
  record->add_option("--rig", rig, "the rig (topics pam/<rig>/...)")->capture_default_str();
  record->add_option("--out", out_file, "the MCAP file to write")->required();
  record->add_flag("--all", all,
                   "every topic, the profile transfers too (identity 'recorder'; ~31 MB per iteration each way)");
  record->add_option("--seconds", seconds, "stop after this long (default: on SIGINT/SIGTERM or --until-file)")
      ->check(CLI::Range(0.1, 864000.0));
  record->add_option("--until-file", until_files,
                     "stop 1 s after this file appears (pamctl: the run's controller.exit, .stopping); repeatable");
  record->add_flag("--wait-for-run", wait_for_run,
                   "subscribe to controller/telemetry only once the plant's and the controller's writers are matched "
                   "(pamctl up --record: the controller waits for that reader)");
  record->add_option("--args", run_args, "how the recorded run was started, kept in the file's metadata");
  record->add_option("--domain", domain, "DDS domain (default $PAM_DDS_DOMAIN or 0)")->check(CLI::Range(0, 232));
  replay->add_option("file", in_file, "the MCAP file (pamctl record)")->required()->check(CLI::ExistingFile);
  replay->add_option("--domain", domain, "the DDS domain to publish on: never a live rig's")
      ->required()
      ->check(CLI::Range(0, 232));
  replay->add_option("--rate", replay_rate, "1: as recorded; 2: twice as fast; 0: as fast as the readers take it")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  replay->add_option("--live-domain", live_domain, "the domain of the run going on, refused (pamctl passes it)")
      ->check(CLI::Range(0, 232));
  replay->add_option("--wait", wait_readers, "seconds to wait for a reader before publishing")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 600.0));
  info->add_option("file", in_file, "the MCAP file")->required()->check(CLI::ExistingFile);
  info->add_flag("--args", args_only, "print only how the recorded run was started, one argument per line");
  for (auto* sub : {list, echo, hz}) {
    sub->add_option("--rig", rig, "the rig (topics pam/<rig>/...)")->capture_default_str();
    sub->add_option("--seconds", seconds, "stop after this long (list: 2, hz: 5, echo: never)")
        ->check(CLI::Range(0.1, 86400.0));
    sub->add_option("--domain", domain, "DDS domain (default $PAM_DDS_DOMAIN or 0)")->check(CLI::Range(0, 232));
  }
  for (auto* sub : {echo, hz}) sub->add_option("topic", name, "pam/<rig>/<what> or <what> (plant/state)")->required();
  echo->add_option("--count", count, "stop after this many samples")->check(CLI::Range(1L, 1000000000L));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGTERM, [](int) { g_stop = true; });
  std::signal(SIGPIPE, [](int) { g_stop = true; });
  if (info->parsed()) return info_main(in_file, args_only);
  if (replay->parsed()) return replay_main(in_file, domain, replay_rate, live_domain, wait_readers);
  if (record->parsed()) return record_main(rig, out_file, all, seconds, until_files, run_args, domain, wait_for_run);
  try {
    Discovery discovery;
    bus::DdsOptions o;
    o.domain = domain >= 0 ? domain : bus::default_domain();
    o.security = bus::tool_security("dashboard");
    o.listener = &discovery;
    bus::DdsContext ctx(o, "pam-topic");
    const double t0 = util::monotonic_seconds();
    auto elapsed = [&] { return util::monotonic_seconds() - t0; };
    if (list->parsed()) {
      if (seconds == 0) seconds = 2;
      std::vector<std::pair<TopicInfo, AnyReader>> readers;
      std::vector<std::size_t> counts;
      for (const auto& t : catalog()) {
        const std::string full = "pam/" + rig + "/" + t.what;
        AnyReader r;
        if (!o.security.enabled || t.dashboard) {
          try {
            r = reader_for(ctx, t, full);
          } catch (const bus::DdsError&) {  // not allowed to this identity
          }
        }
        readers.emplace_back(t, r);
        counts.push_back(0);
      }
      while (!g_stop && elapsed() < seconds) {
        ctx.wait(0.05);
        for (std::size_t i = 0; i < readers.size(); ++i)
          if (readers[i].second.drain) counts[i] += readers[i].second.drain(nullptr);
      }
      const double span = elapsed();
      std::printf("%-40s %-32s %7s %7s %10s\n", "topic", "type", "writers", "readers", "rate [Hz]");
      std::lock_guard<std::mutex> l(discovery.m);
      for (std::size_t i = 0; i < readers.size(); ++i) {
        const std::string full = "pam/" + rig + "/" + readers[i].first.what;
        char rate[32];
        if (readers[i].second.drain)
          std::snprintf(rate, sizeof rate, "%.1f", static_cast<double>(counts[i]) / span);
        else
          std::snprintf(rate, sizeof rate, "%s", "(no read)");
        const auto own = ctx.participant()->guid().guidPrefix;
        std::printf("%-40s %-32s %7zu %7zu %10s\n", full.c_str(), readers[i].first.type.c_str(),
                    Discovery::count(discovery.writers[full], own), Discovery::count(discovery.readers[full], own),
                    rate);
      }
      return 0;
    }
    const auto t = resolve(name, rig);
    if (!t) {
      std::fprintf(stderr, "pam-topic: '%s' is not a pam-ilc topic (pam-topic list shows them)\n", name.c_str());
      return 2;
    }
    AnyReader r;
    try {
      r = reader_for(ctx, t->first, t->second);
    } catch (const bus::DdsError& e) {
      std::fprintf(stderr, "pam-topic: cannot read %s with the identity '%s' (%s)\n", t->second.c_str(),
                   o.security.identity.c_str(), e.what());
      return 2;
    }
    if (echo->parsed()) {
      long got = 0;
      while (!g_stop && (seconds == 0 || elapsed() < seconds) && (count == 0 || got < count)) {
        ctx.wait(0.1);
        r.drain([&](const std::string& json) {
          if (count != 0 && got >= count) return;
          std::printf("%s\n", json.c_str());
          ++got;
        });
        std::fflush(stdout);
      }
      return got > 0 ? 0 : 1;
    }
    if (seconds == 0) seconds = 5;
    RateMeter meter(2.0);
    double next = 1.0;
    while (!g_stop && elapsed() < seconds) {
      ctx.wait(0.01);
      const double now = elapsed();
      const std::size_t n = r.drain(nullptr);
      for (std::size_t i = 0; i < n; ++i) meter.add(now);
      if (now >= next) {
        std::printf("%s: %.1f Hz (%llu samples)\n", t->second.c_str(), meter.rate(now),
                    static_cast<unsigned long long>(meter.total()));
        std::fflush(stdout);
        next += 1.0;
      }
    }
    return meter.total() > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pam-topic: %s\n", e.what());
    return 1;
  }
}
