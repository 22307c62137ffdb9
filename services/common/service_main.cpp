#include "services/common/service_main.hpp"

#include <spdlog/spdlog.h>

#include <semaphore.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

#include "config/experiment_config.hpp"
#include "util/version.hpp"

namespace pam::services {

std::atomic<bool> g_stop{false};

namespace {
sem_t g_stop_posted;  // posted by the handler (sem_post is async-signal-safe)

// The contexts to wake on a stop (WakeOnStop). Never destroyed: the watcher may run during exit.
struct Wakers {
  std::mutex m;
  std::vector<bus::DdsContext*> contexts;
};
Wakers& wakers() {
  static auto* w = new Wakers;
  return *w;
}

void on_signal(int) {
  g_stop = true;
  sem_post(&g_stop_posted);
}

// A thread of normal priority, made before a service enters real time (so it stays off SCHED_FIFO),
// that wakes the registered contexts after each signal.
void start_stop_watcher() {
  sem_init(&g_stop_posted, 0, 0);
  std::thread([] {
    for (;;) {
      if (sem_wait(&g_stop_posted) != 0) continue;  // EINTR
      auto& w = wakers();
      std::lock_guard<std::mutex> lock(w.m);
      for (auto* c : w.contexts) c->wake();
    }
  }).detach();
}

// --run-dir: a folder, or a path where one can be made; not a file. Throws ConfigError.
void check_run_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  if (dir.empty()) throw config::ConfigError("", "--run-dir: an empty path");
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (fs::exists(st) && !fs::is_directory(st))
    throw config::ConfigError("", "--run-dir '" + dir + "' exists and is not a folder");
  // The nearest existing parent must be a folder (a path through a file cannot be made).
  fs::path p = fs::absolute(fs::path(dir), ec).parent_path();
  while (!p.empty() && !fs::exists(p, ec) && p != p.parent_path()) p = p.parent_path();
  if (!p.empty() && fs::exists(p, ec) && !fs::is_directory(p, ec))
    throw config::ConfigError("", "--run-dir '" + dir + "': '" + p.string() + "' is a file, not a folder");
}
}  // namespace

int service_main(int argc, char** argv, const std::string& name, const std::string& description,
                 const std::function<void(CLI::App&)>& extra, const ServiceRun& run, const std::string& identity) {
  // What a service writes (its run folder, memory.sqlite and its -wal, the plant's fault record,
  // recordings) is the user's and the group's to read, nobody else's (issue 26): 0750 / 0640.
  ::umask(0027);
  CLI::App app{name + ": " + description};
  app.set_version_flag("--version", util::version_text(name));
  ServiceOptions o;
  int domain = -1;  // -1: not given, $PAM_DDS_DOMAIN or 0
  app.add_option("--config", o.config_file, "YAML experiment file (defaults: Section V)");
  app.add_option("--set", o.overrides, "override any key: --set trial.iterations=3 (repeatable)");
  app.add_option("--run-dir", o.run_dir, "folder for this run's files")->capture_default_str();
  app.add_option("--domain", domain, "DDS domain, 0..232 (default $PAM_DDS_DOMAIN or 0)")
      ->check(CLI::Range(0, 232, "a DDS domain id in [0, 232]"));
  app.add_option("--dds-profiles", o.dds.profiles_file,
                 "DDS XML profiles (default $PAM_DDS_PROFILES or deploy/profiles/pam_loopback.xml)");
  app.add_option("--keystore", o.dds.security.keystore,
                 "DDS Security keystore (default $PAM_KEYSTORE or ~/.local/state/pam-ilc/keys; pamctl keys init)");
  bool check_only = false;
  app.add_flag("--check-config", check_only,
               "load and validate the experiment (and the keystore when security is on), then exit (0: valid, 2: not)");
  std::string get_key;
  app.add_option("--get", get_key,
                 "print one key's effective value (file, then --set), then exit: --get security.enabled");
  if (extra) extra(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  spdlog::set_pattern("%Y-%m-%d %H:%M:%S.%e " + name + " %l: %v");
  // Everything a bad input can break is checked here, before run() creates a DDS participant:
  // exit 2 with one line that says what is wrong.
  config::Experiment experiment;
  std::string estimate;
  try {
    experiment = config::load_experiment(o.config_file, o.overrides);
    if (!get_key.empty()) {
      std::cout << config::get_value(experiment, get_key) << std::endl;
      return 0;
    }
    estimate = config::memory_estimate(experiment).text();
    // The identity is the service's own name (pam-plant: plant), a key pair of the keystore, unless
    // it reads as a dashboard does (pam-foxglove: dashboard).
    o.dds.security.enabled = experiment.security.enabled;
    o.dds.security.identity = !identity.empty() ? identity : name.rfind("pam-", 0) == 0 ? name.substr(4) : name;
    bus::check_security(o.dds.security);
    o.dds.domain = domain >= 0 ? domain : bus::default_domain();
    const std::string profiles = o.dds.profiles_file.empty() ? bus::default_profiles_file() : o.dds.profiles_file;
    for (const auto& f : bus::profile_files(profiles))
      if (!std::ifstream(f))
        throw bus::DdsError("dds: cannot read the DDS profiles file '" + f +
                            "' (--dds-profiles or PAM_DDS_PROFILES); refusing to run on built-in defaults");
    // The participant profile and its network settings (PAM_DDS_ADDRESS, PAM_DDS_PEERS,
    // PAM_DDS_SERVERS): a wrong one is said here, exit 2, not found later and restarted.
    bus::check_participant(o.dds);
    check_run_dir(o.run_dir);
  } catch (const config::ConfigError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const bus::DdsError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {  // nothing a bad input does may end in an abort
    spdlog::error("config: {}", e.what());
    return 2;
  }
  if (check_only) {
    std::cout << name << ": the configuration is valid; " << estimate << std::endl;
    return 0;
  }
  try {
    std::filesystem::create_directories(o.run_dir);
  } catch (const std::exception& e) {
    spdlog::error("--run-dir '{}': cannot create the folder: {}", o.run_dir, e.what());
    return 2;
  }
  if (::access(o.run_dir.c_str(), W_OK | X_OK) != 0) {
    spdlog::error("--run-dir '{}': the folder is not writable", o.run_dir);
    return 2;
  }
  install_stop_handling();
  try {
    return run(experiment, o);
  } catch (const config::ConfigError& e) {  // a service's own options (pam-memory --rigs): not restarted
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}

void install_stop_handling() {
  static std::once_flag once;
  std::call_once(once, [] {
    start_stop_watcher();
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::signal(SIGPIPE, SIG_IGN);
  });
}

WakeOnStop::WakeOnStop(bus::DdsContext& ctx) : ctx_(&ctx) {
  auto& w = wakers();
  std::lock_guard<std::mutex> lock(w.m);
  w.contexts.push_back(ctx_);
  if (g_stop) ctx_->wake();  // a stop that came before
}

WakeOnStop::~WakeOnStop() {
  auto& w = wakers();
  std::lock_guard<std::mutex> lock(w.m);
  w.contexts.erase(std::remove(w.contexts.begin(), w.contexts.end(), ctx_), w.contexts.end());
}

int env_port(const char* var, int fallback, const std::string& who, const std::string& zero_means) {
  const char* env = std::getenv(var);
  if (!env) return fallback;
  char* end = nullptr;
  const long port = std::strtol(env, &end, 10);
  if (*env == '\0' || *end != '\0' || port < 0 || port > 65535) {
    std::fprintf(stderr, "%s: %s = '%s': not a port; accepted: [0, 65535] (0 = %s)\n", who.c_str(), var, env,
                 zero_means.c_str());
    return -1;
  }
  return static_cast<int>(port);
}

}  // namespace pam::services
