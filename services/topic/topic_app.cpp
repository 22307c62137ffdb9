// pam-topic (run as `pamctl topics|echo|hz`): a rig's topics from outside, with the dashboard
// identity when DDS Security is on (PAM_SECURITY, PAM_KEYSTORE, PAM_DDS_IDENTITY).
//   pam-topic list [--rig R] [--seconds 2]          every topic: type, writers, readers, rate
//   pam-topic echo TOPIC [--rig R] [--count N] [--seconds S]   samples as JSON lines
//   pam-topic hz TOPIC [--rig R] [--seconds 5]       the rate, once a second
// TOPIC: pam/<rig>/<what> or <what> (plant/state) with --rig. Exit 0, 1 (nothing came), 2 (usage).
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>

#include "dds/dds_context.hpp"
#include "pam_healthPubSubTypes.h"
#include "pam_memoryPubSubTypes.h"
#include "pam_plantPubSubTypes.h"
#include "pam_telemetryPubSubTypes.h"
#include "pam_trialPubSubTypes.h"
#include "services/topic/topic_tool.hpp"
#include "util/clock.hpp"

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
  void on_publisher_discovery(bus::fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& i) override {
    std::lock_guard<std::mutex> l(m);
    auto& set = writers[i.info.topicName().to_string()];
    if (i.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) set.insert(i.info.guid());
    else if (i.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::REMOVED_WRITER) set.erase(i.info.guid());
  }
  void on_subscriber_discovery(bus::fdds::DomainParticipant*, eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& i) override {
    std::lock_guard<std::mutex> l(m);
    auto& set = readers[i.info.topicName().to_string()];
    if (i.status == eprosima::fastrtps::rtps::ReaderDiscoveryInfo::DISCOVERED_READER) set.insert(i.info.guid());
    else if (i.status == eprosima::fastrtps::rtps::ReaderDiscoveryInfo::REMOVED_READER) set.erase(i.info.guid());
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
AnyReader make_reader<msg::ProfileChunkPubSubType>(bus::DdsContext& ctx, const std::string& topic, const std::string& profile) {
  auto r = ctx.reader<msg::ProfileChunkPubSubType>(topic, profile);
  return {[r](const std::function<void(const std::string&)>& sink) mutable {
    msg::ProfileChunk s;
    std::size_t n = 0;
    while (r.take(s)) {
      ++n;
      if (sink) {
        char b[160];
        std::snprintf(b, sizeof b, "{\"lineage_id\":%llu,\"iteration\":%u,\"transfer_id\":%llu,\"chunk\":%u,\"chunks\":%u,\"count\":%u}",
                      static_cast<unsigned long long>(s.lineage_id()), s.iteration(),
                      static_cast<unsigned long long>(s.transfer_id()), s.chunk(), s.chunks(), s.count());
        sink(b);
      }
    }
    return n;
  }};
}

AnyReader reader_for(bus::DdsContext& ctx, const TopicInfo& t, const std::string& topic) {
  const std::string& ty = t.type;
  if (ty == "pam::msg::PlantState") return make_reader<msg::PlantStatePubSubType>(ctx, topic, t.profile);
  if (ty == "pam::msg::ValveCommand") return make_reader<msg::ValveCommandPubSubType>(ctx, topic, t.profile);
  if (ty == "pam::msg::TrialCommand") return make_reader<msg::TrialCommandPubSubType>(ctx, topic, t.profile);
  if (ty == "pam::msg::TrialStatus") return make_reader<msg::TrialStatusPubSubType>(ctx, topic, t.profile);
  if (ty == "pam::msg::OperatorCommand") return make_reader<msg::OperatorCommandPubSubType>(ctx, topic, t.profile);
  if (ty == "pam::msg::ControllerTelemetry") return make_reader<msg::ControllerTelemetryPubSubType>(ctx, topic, t.profile);
  if (ty == "pam::msg::TelemetrySample") return make_reader<msg::TelemetrySamplePubSubType>(ctx, topic, t.profile);
  if (ty == "pam::msg::IterationSummary") return make_reader<msg::IterationSummaryPubSubType>(ctx, topic, t.profile);
  if (ty == "pam::msg::StoreStatus") return make_reader<msg::StoreStatusPubSubType>(ctx, topic, t.profile);
  if (ty == "pam::msg::Health") return make_reader<msg::HealthPubSubType>(ctx, topic, t.profile);
  if (ty == "pam::msg::MemoryRequest") return make_reader<msg::MemoryRequestPubSubType>(ctx, topic, t.profile);
  if (ty == "pam::msg::MemoryReply") return make_reader<msg::MemoryReplyPubSubType>(ctx, topic, t.profile);
  return make_reader<msg::ProfileChunkPubSubType>(ctx, topic, t.profile);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pam-topic: a rig's DDS topics from outside (pamctl topics | echo TOPIC | hz TOPIC)"};
  app.require_subcommand(1);
  std::string rig = "sim_rig", name;
  double seconds = 0;
  long count = 0;
  int domain = -1;
  auto* list = app.add_subcommand("list", "every topic of the rig: type, writers, readers, rate");
  auto* echo = app.add_subcommand("echo", "print each sample of TOPIC as a JSON line");
  auto* hz = app.add_subcommand("hz", "print TOPIC's rate once a second");
  for (auto* sub : {list, echo, hz}) {
    sub->add_option("--rig", rig, "the rig (topics pam/<rig>/...)")->capture_default_str();
    sub->add_option("--seconds", seconds, "stop after this long (list: 2, hz: 5, echo: never)")->check(CLI::Range(0.1, 86400.0));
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
        if (readers[i].second.drain) std::snprintf(rate, sizeof rate, "%.1f", static_cast<double>(counts[i]) / span);
        else std::snprintf(rate, sizeof rate, "%s", "(no read)");
        const auto own = ctx.participant()->guid().guidPrefix;
        std::printf("%-40s %-32s %7zu %7zu %10s\n", full.c_str(), readers[i].first.type.c_str(),
                    Discovery::count(discovery.writers[full], own), Discovery::count(discovery.readers[full], own), rate);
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
