// pam-topic (run as `pamctl topics|echo|hz|record|replay`): a rig's topics from outside, with the
// dashboard identity when DDS Security is on (PAM_SECURITY, PAM_KEYSTORE, PAM_DDS_IDENTITY).
//   pam-topic list [--rig R] [--seconds 2]          every topic: type, writers, readers, rate
//   pam-topic echo TOPIC [--rig R] [--count N] [--seconds S] [--timeout S]   samples as JSON lines
//   pam-topic hz TOPIC [--rig R] [--seconds 5]       the rate, once a second
//   pam-topic record --out FILE [--rig R] [--all] [--seconds S] [--until-file F] [--args TEXT]
//        the monitoring topics (--all: every topic, with the identity 'recorder') into an MCAP file
//   pam-topic replay FILE --domain N [--rate X] [--live-domain D] [--wait S]
//        publishes a recording again, plain DDS (no security), on a domain of its own
//   pam-topic info FILE [--args]                     a recording's channels and counts (or its args)
// TOPIC: pam/<rig>/<what> or <what> (plant/state) with --rig. Exit 0, 1 (nothing came), 2 (usage).
#include <CLI/CLI.hpp>

#include <algorithm>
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
#include "services/topic/topic_dds.hpp"
#include "services/topic/topic_files.hpp"
#include "services/topic/topic_tool.hpp"
#include "util/clock.hpp"
#include "util/version.hpp"

using namespace pam;
using namespace pam::services::topic;

namespace {

std::atomic<bool> g_stop{false};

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
  double timeout = 0;
  echo->add_option("--timeout", timeout, "give up (exit 1) when no sample came within this long; 0 = wait")
      ->check(CLI::Range(0.0, 86400.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGTERM, [](int) { g_stop = true; });
  std::signal(SIGPIPE, [](int) { g_stop = true; });
  if (info->parsed()) return info_main(in_file, args_only);
  if (replay->parsed()) return replay_main(in_file, domain, replay_rate, live_domain, wait_readers, g_stop);
  if (record->parsed())
    return record_main(rig, out_file, all, seconds, until_files, run_args, domain, wait_for_run, g_stop);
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
      for (std::size_t i = 0; i < readers.size(); ++i)  // every sample published, not only those kept
        if (readers[i].second.published) counts[i] = std::max<std::size_t>(counts[i], readers[i].second.published());
      // What discovery found (others' endpoints: this tool's own readers do not count): the rig's
      // topics that have a writer or a reader, and the other rigs on the domain.
      std::lock_guard<std::mutex> l(discovery.m);
      const auto own = ctx.participant()->guid().guidPrefix;
      auto present = [&](const std::string& full) {
        return Discovery::count(discovery.writers[full], own) + Discovery::count(discovery.readers[full], own) > 0;
      };
      std::set<std::string> other_rigs;
      for (const auto* by_topic : {&discovery.writers, &discovery.readers})
        for (const auto& [topic, guids] : *by_topic) {
          if (topic.rfind("pam/", 0) != 0 || Discovery::count(guids, own) == 0) continue;
          const std::string r = topic.substr(4, topic.find('/', 4) - 4);
          if (r != rig) other_rigs.insert(r);
        }
      std::string others;
      for (const auto& r : other_rigs) others += (others.empty() ? "" : ", ") + r;
      std::size_t shown = 0;
      for (std::size_t i = 0; i < readers.size(); ++i) {
        const std::string full = "pam/" + rig + "/" + readers[i].first.what;
        if (!present(full)) continue;
        if (shown++ == 0) std::printf("%-40s %-32s %7s %7s %10s\n", "topic", "type", "writers", "readers", "rate [Hz]");
        char rate[32];
        if (readers[i].second.drain)
          std::snprintf(rate, sizeof rate, "%.1f", static_cast<double>(counts[i]) / span);
        else
          std::snprintf(rate, sizeof rate, "%s", "(no read)");
        std::printf("%-40s %-32s %7zu %7zu %10s\n", full.c_str(), readers[i].first.type.c_str(),
                    Discovery::count(discovery.writers[full], own), Discovery::count(discovery.readers[full], own),
                    rate);
      }
      if (shown == 0 && others.empty())
        std::printf("pamctl topics: nothing on domain %d\n", o.domain);
      else if (shown == 0)
        std::printf("pamctl topics: nothing of rig %s on domain %d; rigs there: %s (--rig)\n", rig.c_str(), o.domain,
                    others.c_str());
      else if (!others.empty())
        std::printf("other rigs on domain %d: %s (--rig)\n", o.domain, others.c_str());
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
    // What a silent topic is waiting for, in one line (stderr: stdout stays the samples).
    const std::string where = t->second + " on domain " + std::to_string(o.domain) + " (rig " + rig + ")";
    if (echo->parsed()) {
      long got = 0;
      bool said = false;
      while (!g_stop && (seconds == 0 || elapsed() < seconds) && (count == 0 || got < count)) {
        if (got == 0 && timeout > 0 && elapsed() >= timeout) {
          std::fprintf(stderr, "pam-topic: nothing on %s within %g s (%zu writers matched)\n", where.c_str(), timeout,
                       r.writers());
          return 1;
        }
        if (!said && elapsed() > 0.5 && r.writers() == 0) {
          std::fprintf(stderr, "pam-topic: waiting for a writer of %s ...\n", where.c_str());
          said = true;
        }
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
    // The rate from the writers' sequence numbers: every sample published counts, also those the
    // reader's history overwrote before this loop took them (a per-sample topic at 5 kHz).
    RateMeter meter(2.0);
    double next = 1.0;
    std::uint64_t counted = 0;
    while (!g_stop && elapsed() < seconds) {
      ctx.wait(0.01);
      const double now = elapsed();
      r.drain(nullptr);
      const std::uint64_t published = r.published();
      meter.add(now, published - counted);
      counted = published;
      if (now >= next) {
        const std::size_t writers = r.writers();
        std::printf("%s: %.1f Hz (%llu samples)%s\n", t->second.c_str(), meter.rate(now),
                    static_cast<unsigned long long>(meter.total()),
                    writers == 0 ? (" - no writer of it on domain " + std::to_string(o.domain) +
                                    " (is the rig running? pamctl topics lists what is there)")
                                       .c_str()
                                 : "");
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
