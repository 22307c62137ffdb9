// The skeleton every DDS service shares: standard flags, signal handling, start-up errors.
//   main() { return pam::services::service_main(argc, argv, "pam-plant", "...", run); }
#pragma once

#include <CLI/CLI.hpp>

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "bus/dds_context.hpp"
#include "config/experiment.hpp"

namespace pam::services {

struct ServiceOptions {
  std::string config_file;               // --config
  std::vector<std::string> overrides;    // --set key=value
  std::string run_dir = "runs/current";  // --run-dir: where files are written
  bus::DdsOptions dds;                   // --domain, --dds-profiles
};

// Set by SIGINT/SIGTERM; services poll it between waits.
extern std::atomic<bool> g_stop;

// The SIGINT/SIGTERM handlers (g_stop) and the thread that wakes the WakeOnStop contexts; once per
// process (service_main calls it before run).
void install_stop_handling();

// While it lives, SIGINT/SIGTERM also wake `ctx`'s wait() at once (from a thread of service_main's:
// a wait-set's trigger is not async-signal-safe, the handler only posts a semaphore), so that a stop
// does not wait out a poll interval.
class WakeOnStop {
 public:
  explicit WakeOnStop(bus::DdsContext& ctx);
  ~WakeOnStop();
  WakeOnStop(const WakeOnStop&) = delete;
  WakeOnStop& operator=(const WakeOnStop&) = delete;

 private:
  bus::DdsContext* ctx_;
};

using ServiceRun = std::function<int(const config::Experiment&, const ServiceOptions&)>;

// Parses the standard flags (plus `extra` ones a service adds), loads and validates the
// experiment, installs the signal handlers and runs. Exit codes: 0 done, 1 runtime error,
// 2 configuration error. `identity`: its DDS Security identity (empty: the name's, pam-plant: plant).
int service_main(int argc, char** argv, const std::string& name, const std::string& description,
                 const std::function<void(CLI::App&)>& extra, const ServiceRun& run, const std::string& identity = "");

// A port from the environment variable `var` (so that pamctl can pass it: PAM_HTTP_PORT=N pamctl run):
// `fallback` when unset, -1 (said on stderr, for exit 2) when it is not a whole number in [0, 65535].
int env_port(const char* var, int fallback, const std::string& who, const std::string& zero_means);

}  // namespace pam::services
