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
