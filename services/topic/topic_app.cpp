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
//   pam-topic recover FILE [--out F]                 a whole, indexed copy of a recording cut short
// TOPIC: pam/<rig>/<what> or <what> (plant/state) with --rig. Exit 0, 1 (nothing came), 2 (usage).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "services/common/service_main.hpp"
#include "services/topic/topic_files.hpp"
#include "services/topic/topic_live.hpp"
#include "util/version.hpp"

using namespace pam::services::topic;
using pam::services::g_stop;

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
  auto* recover =
      app.add_subcommand("recover", "a whole, indexed copy of a recording cut short (default FILE.recovered.mcap)");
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
  std::string recovered;
  recover->add_option("file", in_file, "the MCAP file (pamctl record), whole or cut short")
      ->required()
      ->check(CLI::ExistingFile);
  recover->add_option("--out", recovered,
                      "the copy to write (must not exist; default FILE without .mcap + .recovered.mcap)");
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
  // The services' stop: SIGINT/SIGTERM set g_stop and wake the commands' wait-sets (WakeOnStop);
  // SIGPIPE is ignored, and echo and hz end when their output is gone.
  pam::services::install_stop_handling();
  if (info->parsed()) return info_main(in_file, args_only);
  if (recover->parsed()) {
    if (recovered.empty())
      recovered = (in_file.size() > 5 && in_file.compare(in_file.size() - 5, 5, ".mcap") == 0
                       ? in_file.substr(0, in_file.size() - 5)
                       : in_file) +
                  ".recovered.mcap";
    return recover_main(in_file, recovered);
  }
  if (replay->parsed()) return replay_main(in_file, domain, replay_rate, live_domain, wait_readers, g_stop);
  if (record->parsed())
    return record_main(rig, out_file, all, seconds, until_files, run_args, domain, wait_for_run, g_stop);
  try {
    const LiveOptions live{rig, domain, seconds};
    if (list->parsed()) return list_main(live, g_stop);
    if (echo->parsed()) return echo_main(live, name, count, timeout, g_stop);
    return hz_main(live, name, g_stop);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pam-topic: %s\n", e.what());
    return 1;
  }
}
