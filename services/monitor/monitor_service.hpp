// pam-monitor's loop, apart from DDS: each message taken from its topics goes to one of the on_*
// methods; it recomputes the metrics (MonitorCore), prints the live table, feeds the live page,
// compares with what the controller reported, and notices services that went silent (a clock
// given to on_health() and check_silence()). Writes nothing on DDS; takes the domain's types
// (pam-monitor's app maps the messages with services/common/wire).
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>

#include "math/metrics.hpp"
#include "services/common/domain.hpp"
#include "services/monitor/live_feed.hpp"
#include "services/monitor/monitor_core.hpp"

namespace pam::services {

class MonitorService {
 public:
  // `live`: the live page's feed, or nullptr. The table goes to `table` (stdout in the app).
  MonitorService(const config::Experiment& e, const std::string& run_dir, bool traces, double trace_period,
                 LiveFeed* live, std::FILE* table);

  // One sample of controller/telemetry (a batch's rows: wire::for_each_sample).
  void on_telemetry(const TelemetrySample& s);
  void on_summary(const math::IterationMetrics& r);
  // Also writes RUN_DIR/progress.txt (what pamctl run shows within an iteration): one line
  // "ITERATION SAMPLES_DONE SAMPLES_TOTAL STATE", replaced whole (written aside, then renamed).
  void on_status(const PlantView& s);
  void on_store(const StoreView& s);
  void on_health(const HealthView& h, double now);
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
