// pam-monitor: read-only. Reads pam/<rig>/controller/telemetry, pam/<rig>/controller/metrics,
// pam/<rig>/trial/status, pam/<rig>/memory/status and pam/<rig>/health; writes nothing on DDS.
// Recomputes every iteration's metrics from the wire with pam-sim's code (an independent check
// of the constraint), writes RUN_DIR/summary.csv and RUN_DIR/iteration_K.csv like pam-sim, prints
// a live table, and reports services that went silent.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <map>

#include "dds/topics.hpp"
#include "pam_healthPubSubTypes.h"
#include "pam_memoryPubSubTypes.h"
#include "pam_telemetryPubSubTypes.h"
#include "pam_trialPubSubTypes.h"
#include "services/common/service_main.hpp"
#include "services/monitor/monitor_core.hpp"

namespace pam::services {
namespace {

bool g_no_traces = false;
double g_trace_period = 1e-3;

int run_monitor(const config::Experiment& e, const ServiceOptions& o) {
  bus::DdsContext ctx(o.dds, "pam-monitor");
  auto telemetry_r = ctx.reader<msg::ControllerTelemetryPubSubType>(bus::topic::telemetry(e.rig), "telemetry");
  auto metrics_r = ctx.reader<msg::IterationSummaryPubSubType>(bus::topic::metrics(e.rig), "latched");
  auto status_r = ctx.reader<msg::TrialStatusPubSubType>(bus::topic::trial_status(e.rig), "latched");
  auto store_r = ctx.reader<msg::StoreStatusPubSubType>(bus::topic::memory_status(e.rig), "latched");
  auto health_r = ctx.reader<msg::HealthPubSubType>(bus::topic::health(e.rig), "request");
  MonitorCore core(e, o.run_dir, !g_no_traces, g_trace_period);
  spdlog::info("rig '{}': writing {}/summary.csv", e.rig, o.run_dir);
  std::printf("%5s %10s %6s %7s %10s %10s %9s %8s\n", "iter", "J", "J<b_s", "thm(29)", "max|e1|", "max|e1|t>2",
              "max|u|", "clipped");
  std::fflush(stdout);

  using Clock = std::chrono::steady_clock;
  std::map<std::string, Clock::time_point> last_seen;
  std::map<std::string, bool> silent;
  msg::ControllerTelemetry t;
  msg::IterationSummary m;
  msg::TrialStatus st;
  msg::StoreStatus ss;
  msg::Health h;
  std::uint64_t last_safe = 0, last_store_iteration = 0;
  while (!g_stop) {
    ctx.wait(0.2);
    while (telemetry_r.take(t)) {
      for (std::uint32_t i = 0; i < t.count() && i < msg::TELEMETRY_ROWS; ++i) {
        const msg::TelemetryRow& x = t.rows()[i];
        TelemetrySample s;
        s.iteration = t.iteration();
        s.sample = x.sample();
        s.row = {x.t(), x.x1(), x.x2(), x.x1d(), x.x2d(), x.e1(), x.e2(), x.s(), x.s_phi(), x.u1(), x.u2(), x.u(),
                 x.u_l(), x.u_r()};
        s.fault = x.fault();
        s.clipped = x.clipped();
        if (const auto done = core.add(s)) {
          std::printf("%5u %10.4g %6s %7s %10.4g %10.4g %9.4g %8llu\n", done->iteration, done->J,
                      done->constraint_ok ? "yes" : "NO", done->theorem_bound_ok ? "yes" : "NO", done->max_abs_e1,
                      done->max_abs_e1_after_settle, done->max_abs_u,
                      static_cast<unsigned long long>(done->valve_clipped_samples));
          std::fflush(stdout);
        }
      }
    }
    while (metrics_r.take(m)) {
      math::IterationMetrics r;
      r.iteration = m.iteration();
      r.J = m.J();
      r.constraint_ok = m.constraint_ok();
      r.theorem_bound_ok = m.theorem_bound_ok();
      r.max_abs_e1 = m.max_abs_e1();
      r.max_abs_e1_after_settle = m.max_abs_e1_after_2s();
      r.rms_e1 = m.rms_e1();
      r.max_abs_u = m.max_abs_u();
      r.rms_u = m.rms_u();
      r.valve_clipped_samples = m.valve_clipped_samples();
      r.samples = m.samples();
      if (const auto diff = core.reported(r)) spdlog::warn("MISMATCH {}", *diff);
    }
    while (status_r.take(st)) {
      if (st.safe_events() > last_safe) {
        spdlog::warn("plant went safe in iteration {} (reason {}; {} safe events so far)", st.iteration(),
                     st.safe_reason(), st.safe_events());
        last_safe = st.safe_events();
      }
    }
    while (store_r.take(ss)) {
      if (ss.latest_iteration() != last_store_iteration) {
        spdlog::info("memory holds iteration {} of lineage {} ({} bytes, checksum {:016x})", ss.latest_iteration(),
                     ss.lineage_id(), ss.latest_bytes(), ss.latest_checksum());
        last_store_iteration = ss.latest_iteration();
      }
    }
    while (health_r.take(h)) {
      const std::string who = h.service().to_string();
      last_seen[who] = Clock::now();
      if (silent[who]) {
        spdlog::info("{} is back (pid {})", who, h.pid());
        silent[who] = false;
      }
      if (h.kind() != msg::HEALTH_ALIVE) spdlog::info("[{}] {}", who, h.message().to_string());
    }
    for (auto& [who, seen] : last_seen) {
      const double quiet = std::chrono::duration<double>(Clock::now() - seen).count();
      if (quiet > 3.0 && !silent[who]) {
        spdlog::warn("{} has been silent for {:.1f} s", who, quiet);
        silent[who] = true;
      }
    }
  }
  if (core.gaps() > 0) spdlog::warn("{} iterations had gaps in the telemetry and were not recomputed", core.gaps());
  return 0;
}

}  // namespace
}  // namespace pam::services

int main(int argc, char** argv) {
  using namespace pam::services;
  return service_main(
      argc, argv, "pam-monitor", "read-only: metrics recomputed from the wire, summary.csv, traces, a live table",
      [](CLI::App& app) {
        app.add_flag("--no-traces", g_no_traces, "do not write iteration_K.csv traces");
        app.add_option("--trace-period", g_trace_period, "seconds between trace rows; 0 = every sample")
            ->capture_default_str();
      },
      run_monitor);
}
