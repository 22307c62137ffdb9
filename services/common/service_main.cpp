#include "services/common/service_main.hpp"

#include <spdlog/spdlog.h>

#include <csignal>
#include <filesystem>

#include "config/experiment_config.hpp"

namespace pam::services {

std::atomic<bool> g_stop{false};

namespace {
void on_signal(int) { g_stop = true; }
}  // namespace

int service_main(int argc, char** argv, const std::string& name, const std::string& description,
                 const std::function<void(CLI::App&)>& extra, const ServiceRun& run) {
  CLI::App app{name + ": " + description};
  ServiceOptions o;
  o.dds.domain = -1;
  app.add_option("--config", o.config_file, "YAML experiment file (defaults: Section V)");
  app.add_option("--set", o.overrides, "override any key: --set trial.iterations=3 (repeatable)");
  app.add_option("--run-dir", o.run_dir, "folder for this run's files")->capture_default_str();
  app.add_option("--domain", o.dds.domain, "DDS domain (default $PAM_DDS_DOMAIN or 0)");
  app.add_option("--dds-profiles", o.dds.profiles_file, "DDS XML profiles (default $PAM_DDS_PROFILES or deploy/profiles/pam_loopback.xml)");
  bool check_only = false;
  app.add_flag("--check-config", check_only, "load and validate the experiment, then exit (0: valid, 2: not)");
  if (extra) extra(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  spdlog::set_pattern("%Y-%m-%d %H:%M:%S.%e " + name + " %l: %v");
  config::Experiment experiment;
  try {
    experiment = config::load_experiment(o.config_file, o.overrides);
    if (o.dds.domain < 0) o.dds.domain = bus::default_domain();
  } catch (const config::ConfigError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const bus::DdsError& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  if (check_only) return 0;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    std::filesystem::create_directories(o.run_dir);
    return run(experiment, o);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}

}  // namespace pam::services
