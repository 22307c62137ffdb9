#include "services/monitor/monitor_service.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>

#include "services/common/wire_enums.hpp"

namespace pam::services {

MonitorService::MonitorService(const config::Experiment& e, const std::string& run_dir, bool traces,
                               double trace_period, LiveFeed* live, std::FILE* table)
    : core_(e, run_dir, traces, trace_period), run_dir_(run_dir), live_(live), table_(table) {
  std::fprintf(table_, "%5s %10s %6s %7s %10s %10s %9s %8s\n", "iter", "J", "J<b_s", "thm(29)", "max|e1|", "max|e1|t>2",
               "max|u|", "clipped");
  std::fflush(table_);
}

void MonitorService::on_telemetry(const TelemetrySample& s) {
  if (live_) live_->add(s);
  if (const auto done = core_.add(s)) {
    if (live_) live_->summary(*done);
    std::fprintf(table_, "%5u %10.4g %6s %7s %10.4g %10.4g %9.4g %8llu\n", done->iteration, done->J,
                 done->constraint_ok ? "yes" : "NO", done->theorem_bound_ok ? "yes" : "NO", done->max_abs_e1,
                 done->max_abs_e1_after_settle, done->max_abs_u,
                 static_cast<unsigned long long>(done->valve_clipped_samples));
    std::fflush(table_);
  }
}

void MonitorService::on_summary(const math::IterationMetrics& r) {
  if (const auto diff = core_.reported(r)) {
    spdlog::warn("MISMATCH {}", *diff);
    ++mismatches_;
  }
  if (!core_.recomputed(r.iteration))
    spdlog::warn(
        "iteration {}: its summary row is the controller's report, not recomputed (the monitor missed "
        "telemetry of it; summary_unverified.txt)",
        r.iteration);
  if (live_) live_->summary(r, core_.recomputed(r.iteration));
}

void MonitorService::on_status(const PlantView& st) {
  if (live_) live_->plant(st);
  const std::string tmp = run_dir_ + "/.progress.txt", file = run_dir_ + "/progress.txt";
  if (std::FILE* f = std::fopen(tmp.c_str(), "w")) {
    std::fprintf(f, "%u %llu %llu %s\n", st.iteration, static_cast<unsigned long long>(st.samples_done),
                 static_cast<unsigned long long>(st.samples_total), plant_state_name(st.state));
    if (std::fclose(f) == 0) std::rename(tmp.c_str(), file.c_str());
  }
  if (st.safe_events > last_safe_) {
    spdlog::warn("plant went safe in iteration {} (reason {}; {} safe events so far)", st.iteration, st.safe_reason,
                 st.safe_events);
    last_safe_ = st.safe_events;
  }
}

void MonitorService::on_store(const StoreView& ss) {
  if (live_) live_->store(ss);
  if (ss.latest_iteration != last_store_iteration_) {
    spdlog::info("memory holds iteration {} of lineage {} ({} bytes, checksum {:016x})", ss.latest_iteration,
                 ss.lineage_id, ss.latest_bytes, ss.latest_checksum);
    last_store_iteration_ = ss.latest_iteration;
  }
}

void MonitorService::on_health(const HealthView& h, double now) {
  if (live_) live_->health(h, now);
  last_seen_[h.service] = now;
  if (silent_[h.service]) {
    spdlog::info("{} is back (pid {})", h.service, h.pid);
    silent_[h.service] = false;
  }
  if (h.kind != to_wire(HealthKind::Alive)) spdlog::info("[{}] {}", h.service, h.message);
}

void MonitorService::check_silence(double now) {
  if (live_) live_->monitor_counts(core_.gaps(), mismatches_);
  for (auto& [who, seen] : last_seen_) {
    const double quiet = now - seen;
    if (quiet > 3.0 && !silent_[who]) {
      spdlog::warn("{} has been silent for {:.1f} s", who, quiet);
      silent_[who] = true;
    }
  }
}

bool MonitorService::silent(const std::string& service) const {
  const auto it = silent_.find(service);
  return it != silent_.end() && it->second;
}

void MonitorService::finish() {
  if (core_.gaps() > 0) spdlog::warn("{} iterations had gaps in the telemetry and were not recomputed", core_.gaps());
}

}  // namespace pam::services
