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
#include <filesystem>
#include <memory>
#include <vector>

#include "bus/topics.hpp"
#include "math/law_factory.hpp"
#include "pam_healthPubSubTypes.h"
#include "pam_memoryPubSubTypes.h"
#include "pam_telemetryPubSubTypes.h"
#include "pam_trialPubSubTypes.h"
#include "services/common/liveness.hpp"
#include "services/common/realtime.hpp"
#include "services/common/rigs.hpp"
#include "services/common/service_main.hpp"
#include "services/common/wire.hpp"
#include "services/monitor/live_server.hpp"
#include "services/monitor/monitor_service.hpp"
#include "util/clock.hpp"

namespace pam::services {
namespace {

bool g_no_traces = false;
std::string g_rigs;  // --rigs a,b,c
double g_trace_period = 1e-3;
int g_http_port = 8787;
std::uint64_t g_http_points = 500;
double g_http_rate = 20.0;
std::size_t g_http_clients = 4;
std::string g_chartjs = PAM_CHARTJS_FILE;

double seconds_now() { return util::monotonic_seconds(); }

// The live page, or nothing when --http-port 0 or the port cannot be had (start_live_page).
// `several`: one of pam-monitor --rigs (its page also at /rig/<rig>/); `index`: the first of them,
// whose / is the index of them all.
LivePage live_page(const config::Experiment& e, int port, bool several, bool index) {
  if (port == 0) return {};
  LiveSettings s;
  s.rig = e.rig;
  s.law = math::law_name(e.law.kind);
  s.period = e.trial.period;
  s.samples = e.trial.samples();
  s.iterations = e.trial.iterations;
  s.b_s = e.law.adaptive.b_s;
  s.settle_time = e.metrics.settle_time;
  s.points = g_http_points;
  s.rate = g_http_rate;
  s.max_clients = g_http_clients;
  LiveServerOptions o;
  o.port = port;
  o.chartjs_file = g_chartjs;
  if (several) o.rig = e.rig;
  o.rigs_index = index;
  return start_live_page(s, o);
}

// What the monitor reads of one rig, and what it makes of it.
struct RigWatch {
  bus::Reader<msg::ControllerTelemetry> telemetry;
  bus::Reader<msg::IterationSummary> metrics;
  bus::Reader<msg::TrialStatus> status;
  bus::Reader<msg::StoreStatus> store;
  bus::Reader<msg::Health> health;
  LivePage page;
  std::unique_ptr<MonitorService> service;
};

int run_monitor(const config::Experiment& e, const ServiceOptions& o) {
  const std::vector<config::Experiment> rigs = experiments_for_rigs(e, g_rigs);  // ConfigError: exit 2
  keep_off_realtime_cpus(e, "pam-monitor");  // before any thread: Fast DDS's inherit it
  bus::DdsContext ctx(o.dds, "pam-monitor");
  WakeOnStop wake_on_stop(ctx);
  // (No shared memory: the profile is UDP-only, so killing the monitor cannot take the controller
  // down with a stale shared-memory lock; deploy/profiles/pam_loopback.xml.)
  // One rig: its files in RUN_DIR. Several (--rigs): each rig's in RUN_DIR/<rig>/, its live page on
  // the next port (--http-port, +1, +2, ...).
  std::vector<std::unique_ptr<RigWatch>> watches;
  for (std::size_t i = 0; i < rigs.size(); ++i) {
    const auto& r = rigs[i];
    std::string dir = o.run_dir;
    if (rigs.size() > 1) {
      dir = o.run_dir + "/" + r.rig;
      std::error_code ec;
      std::filesystem::create_directories(dir, ec);
      if (ec) {
        spdlog::error("cannot create {}: {}", dir, ec.message());
        return 2;
      }
    }
    auto w = std::make_unique<RigWatch>();
    w->telemetry = ctx.reader<msg::ControllerTelemetryPubSubType>(bus::topic::telemetry(), r.rig);
    w->metrics = ctx.reader<msg::IterationSummaryPubSubType>(bus::topic::metrics(), r.rig);
    w->status = ctx.reader<msg::TrialStatusPubSubType>(bus::topic::trial_status(), r.rig);
    w->store = ctx.reader<msg::StoreStatusPubSubType>(bus::topic::memory_status(), r.rig);
    w->health = ctx.reader<msg::HealthPubSubType>(bus::topic::health(), r.rig);
    w->page = live_page(r, g_http_port == 0 ? 0 : g_http_port + static_cast<int>(i), rigs.size() > 1,
                        rigs.size() > 1 && i == 0);
    spdlog::info("rig '{}': writing {}/summary.csv", r.rig, dir);
    w->service = std::make_unique<MonitorService>(r, dir, !g_no_traces, g_trace_period, w->page.feed.get(), stdout);
    watches.push_back(std::move(w));
  }
  if (rigs.size() > 1 && watches.front()->page.server) {  // the index at / of the first rig's port
    std::vector<RigPage> pages;
    for (const auto& w : watches)
      if (w->page.server) pages.push_back({w->page.feed->settings().rig, w->page.server->port()});
    watches.front()->page.server->set_rigs(pages);
    spdlog::info("the rigs' index on http://127.0.0.1:{}/ (each rig's page at /rig/<rig>/ of its port)",
                 watches.front()->page.server->port());
  }
  Liveness liveness(o.run_dir + "/monitor.alive");  // the monitor publishes no health: its heartbeat only
  liveness.ready();
  msg::ControllerTelemetry t;
  msg::IterationSummary m;
  msg::TrialStatus st;
  msg::StoreStatus ss;
  msg::Health h;
  while (!g_stop) {
    ctx.wait(0.2);
    for (auto& w : watches) {
      while (w->telemetry.take(t))
        wire::for_each_sample(t, [&](const TelemetrySample& s) { w->service->on_telemetry(s); });
      while (w->metrics.take(m)) w->service->on_summary(wire::from_wire(m));
      while (w->status.take(st)) w->service->on_status(wire::from_wire(st));
      while (w->store.take(ss)) w->service->on_store(wire::from_wire(ss));
      while (w->health.take(h)) w->service->on_health(wire::from_wire(h), seconds_now());
      w->service->check_silence(seconds_now());
    }
    liveness.beat();
  }
  for (auto& w : watches) {
    if (w->page.server) w->page.server->stop();
    w->service->finish();
  }
  return 0;
}

}  // namespace
}  // namespace pam::services

int main(int argc, char** argv) {
  using namespace pam::services;
  g_http_port = env_port("PAM_HTTP_PORT", g_http_port, "pam-monitor", "no page");
  if (g_http_port < 0) return 2;
  return service_main(
      argc, argv, "pam-monitor", "read-only: metrics recomputed from the wire, summary.csv, traces, a live table",
      [](CLI::App& app) {
        app.add_flag("--no-traces", g_no_traces, "do not write iteration_K.csv traces");
        app.add_option("--rigs", g_rigs,
                       "watch several rigs: a,b,c (each rig's files in RUN_DIR/<rig>/, its live page on the next "
                       "port); default: the experiment's rig");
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
        app.add_option("--http-clients", g_http_clients,
                       "at most this many event streams at once (a new browser replaces the oldest)")
            ->capture_default_str()
            ->check(CLI::Range(std::size_t{1}, std::size_t{32}));
        app.add_option("--chartjs", g_chartjs, "Chart.js file the page loads (Debian libjs-chart.js)")
            ->capture_default_str();
      },
      run_monitor);
}
