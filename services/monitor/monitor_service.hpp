// pam-monitor's loop, apart from DDS: each message taken from its topics goes to one of the on_*
// methods; it recomputes the metrics (MonitorCore), prints the live table, feeds the live page,
// compares with what the controller reported, and notices services that went silent (a clock
// given to on_health() and check_silence()). Writes nothing on DDS.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>

#include "pam_health.h"
#include "pam_memory.h"
#include "pam_telemetry.h"
#include "pam_trial.h"
#include "services/monitor/live_feed.hpp"
#include "services/monitor/monitor_core.hpp"

namespace pam::services {

class MonitorService {
 public:
  // `live`: the live page's feed, or nullptr. The table goes to `table` (stdout in the app).
  MonitorService(const config::Experiment& e, const std::string& run_dir, bool traces, double trace_period,
                 LiveFeed* live, std::FILE* table);

  void on_telemetry(const msg::ControllerTelemetry& t);
  void on_summary(const msg::IterationSummary& m);
  // Also writes RUN_DIR/progress.txt (what pamctl run shows within an iteration): one line
  // "ITERATION SAMPLES_DONE SAMPLES_TOTAL STATE", replaced whole (written aside, then renamed).
  void on_status(const msg::TrialStatus& s);
  void on_store(const msg::StoreStatus& s);
  void on_health(const msg::Health& h, double now);
  // Services not heard for 3 s are reported once (and again when they are back); the page gets
  // the monitor's counters.
  void check_silence(double now);
  // At the end: the gaps that were not recomputed.
  void finish();

  std::uint64_t mismatches() const noexcept { return mismatches_; }
  const MonitorCore& core() const noexcept { return core_; }
  // Services heard from and now silent.
  bool silent(const std::string& service) const;

 private:
  MonitorCore core_;
  std::string run_dir_;
  LiveFeed* live_;
  std::FILE* table_;
  std::uint64_t mismatches_ = 0;
  std::uint64_t last_safe_ = 0, last_store_iteration_ = 0;
  std::map<std::string, double> last_seen_;
  std::map<std::string, bool> silent_;
};

}  // namespace pam::services
