// pam-monitor: read-only. Reads pam/<rig>/controller/telemetry, pam/<rig>/controller/metrics,
// pam/<rig>/trial/status, pam/<rig>/memory/status and pam/<rig>/health; writes nothing on DDS.
// Recomputes every iteration's metrics from the wire with pam-sim's code (an independent check
// of the constraint), writes RUN_DIR/summary.csv and RUN_DIR/iteration_K.csv like pam-sim, prints
// a live table, and reports services that went silent (MonitorService, monitor_service.hpp).
// Serves the live page on 127.0.0.1 (--http-port; LiveFeed and LiveServer): this loop hands the
// page what it takes from DDS and never waits for a browser.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <memory>

#include "dds/topics.hpp"
#include "pam_healthPubSubTypes.h"
#include "pam_memoryPubSubTypes.h"
#include "pam_telemetryPubSubTypes.h"
#include "pam_trialPubSubTypes.h"
#include "services/common/liveness.hpp"
#include "services/common/realtime.hpp"
#include "services/common/service_main.hpp"
#include "services/monitor/live_server.hpp"
#include "services/monitor/monitor_service.hpp"
#include "util/clock.hpp"

namespace pam::services {
namespace {

bool g_no_traces = false;
double g_trace_period = 1e-3;
int g_http_port = 8787;
std::uint64_t g_http_points = 500;
double g_http_rate = 20.0;
std::size_t g_http_clients = 4;
std::string g_chartjs = PAM_CHARTJS_FILE;

double seconds_now() { return util::monotonic_seconds(); }

// The live page, or nothing when --http-port 0 or the port cannot be had (the monitor's files
// matter more than its page, so that is a warning, not an exit).
struct LivePage {
  std::unique_ptr<LiveFeed> feed;
  std::unique_ptr<LiveServer> server;
};

LivePage start_live_page(const config::Experiment& e) {
  LivePage p;
  if (g_http_port == 0) return p;
  LiveSettings s;
  s.rig = e.rig;
  s.law = math::law_name(e.law.kind);
  s.period = e.trial.period;
  s.samples = e.trial.samples();
  s.iterations = e.trial.iterations;
  s.b_s = e.law.adaptive.b_s;
  s.settle_time = e.settle_time;
  s.points = g_http_points;
  s.rate = g_http_rate;
  s.max_clients = g_http_clients;
  p.feed = std::make_unique<LiveFeed>(s);
  LiveServerOptions o;
  o.port = g_http_port;
  o.chartjs_file = g_chartjs;
  try {
    p.server = std::make_unique<LiveServer>(*p.feed, o);
    p.server->start();
    spdlog::info("live page on http://127.0.0.1:{}/ (every {}th sample, at most {} points per chart, {} updates/s)",
                 p.server->port(), p.feed->decimator().stride(), s.points, s.rate);
  } catch (const std::exception& x) {
    spdlog::warn("{}; going on without the live page", x.what());
    p.server.reset();
    p.feed.reset();
  }
  return p;
}

int run_monitor(const config::Experiment& e, const ServiceOptions& o) {
  keep_off_realtime_cpus(e, "pam-monitor");  // before any thread: Fast DDS's inherit it
  bus::DdsContext ctx(o.dds, "pam-monitor");
  // (No shared memory: the profile is UDP-only, so killing the monitor cannot take the controller
  // down with a stale shared-memory lock; deploy/profiles/pam_loopback.xml.)
  auto telemetry_r = ctx.reader<msg::ControllerTelemetryPubSubType>(bus::topic::telemetry(e.rig), "telemetry");
  auto metrics_r = ctx.reader<msg::IterationSummaryPubSubType>(bus::topic::metrics(e.rig), "latched");
  auto status_r = ctx.reader<msg::TrialStatusPubSubType>(bus::topic::trial_status(e.rig), "latched");
  auto store_r = ctx.reader<msg::StoreStatusPubSubType>(bus::topic::memory_status(e.rig), "latched");
  auto health_r = ctx.reader<msg::HealthPubSubType>(bus::topic::health(e.rig), "request");
  LivePage page = start_live_page(e);
  spdlog::info("rig '{}': writing {}/summary.csv", e.rig, o.run_dir);
  MonitorService service(e, o.run_dir, !g_no_traces, g_trace_period, page.feed.get(), stdout);
  Liveness liveness(o.run_dir + "/monitor.alive");  // the monitor publishes no health: its heartbeat only
  liveness.ready();
  msg::ControllerTelemetry t;
  msg::IterationSummary m;
  msg::TrialStatus st;
  msg::StoreStatus ss;
  msg::Health h;
  while (!g_stop) {
    ctx.wait(0.2);
    while (telemetry_r.take(t)) service.on_telemetry(t);
    while (metrics_r.take(m)) service.on_summary(m);
    while (status_r.take(st)) service.on_status(st);
    while (store_r.take(ss)) service.on_store(ss);
    while (health_r.take(h)) service.on_health(h, seconds_now());
    service.check_silence(seconds_now());
    liveness.beat();
  }
  if (page.server) page.server->stop();
  service.finish();
  return 0;
}

}  // namespace
}  // namespace pam::services

int main(int argc, char** argv) {
  using namespace pam::services;
  if (const char* env = std::getenv("PAM_HTTP_PORT")) {  // so that pamctl can pass it: PAM_HTTP_PORT=N pamctl run
    char* end = nullptr;
    const long port = std::strtol(env, &end, 10);
    if (*env == '\0' || *end != '\0' || port < 0 || port > 65535) {
      std::fprintf(stderr, "pam-monitor: PAM_HTTP_PORT = '%s': not a port; accepted: [0, 65535] (0 = no page)\n", env);
      return 2;
    }
    g_http_port = static_cast<int>(port);
  }
  return service_main(
      argc, argv, "pam-monitor", "read-only: metrics recomputed from the wire, summary.csv, traces, a live table",
      [](CLI::App& app) {
        app.add_flag("--no-traces", g_no_traces, "do not write iteration_K.csv traces");
        app.add_option("--trace-period", g_trace_period, "seconds between trace rows; 0 = every sample")
            ->capture_default_str();
        app.add_option("--http-port", g_http_port,
                       "port of the live page on 127.0.0.1 (default $PAM_HTTP_PORT or 8787); 0 = no page")
            ->check(CLI::Range(0, 65535));
        app.add_option("--http-points", g_http_points, "at most this many points per chart per iteration")
            ->capture_default_str()
            ->check(CLI::Range(std::uint64_t{10}, std::uint64_t{100000}));
        app.add_option("--http-rate", g_http_rate, "at most this many updates per second to each browser")
            ->capture_default_str()
            ->check(CLI::Range(0.5, 50.0));
        app.add_option("--http-clients", g_http_clients, "at most this many event streams at once (a new browser replaces the oldest)")
            ->capture_default_str()
            ->check(CLI::Range(std::size_t{1}, std::size_t{32}));
        app.add_option("--chartjs", g_chartjs, "Chart.js file the page loads (Debian libjs-chart.js)")
            ->capture_default_str();
      },
      run_monitor);
}
