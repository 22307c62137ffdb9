// pam-monitor's bookkeeping, apart from DDS: recomputes each iteration's metrics from the
// telemetry seen on the wire with the same accumulator as pam-sim, writes summary.csv and the
// traces like pam-sim does, compares with what the controller reported, and notices gaps.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "config/experiment.hpp"
#include "io/run_files.hpp"
#include "math/metrics.hpp"
#include "services/common/domain.hpp"

namespace pam::services {

class MonitorCore {
 public:
  MonitorCore(const config::Experiment& e, std::string dir, bool traces, double trace_period);

  // Returns the metrics of an iteration when this sample completed it.
  std::optional<math::IterationMetrics> add(const TelemetrySample& s);
  // What the controller published for an iteration (after committing it). Returns a message when
  // it disagrees with what the monitor computed.
  std::optional<std::string> reported(const math::IterationMetrics& m);

  const std::map<std::uint32_t, math::IterationMetrics>& rows() const noexcept { return rows_; }
  std::uint64_t gaps() const noexcept { return gaps_; }
  // Whether iteration k's row was recomputed from the wire (false: taken from the controller's
  // report, listed in RUN_DIR/summary_unverified.txt; summary.csv keeps pam-sim's format).
  bool recomputed(std::uint32_t k) const { return rows_.count(k) > 0; }

 private:
  void write_summary();
  void write_unverified();
  config::Experiment e_;
  std::string dir_;
  bool traces_;
  std::uint64_t stride_;
  std::uint64_t samples_;
  math::MetricsAccumulator acc_;
  std::uint32_t iteration_ = 0;
  std::uint64_t expected_ = 0;
  bool complete_ = false;
  std::unique_ptr<io::TraceWriter> trace_;
  std::map<std::uint32_t, math::IterationMetrics> rows_;      // recomputed from the wire
  std::map<std::uint32_t, math::IterationMetrics> reported_;  // from the controller
  std::uint64_t gaps_ = 0;
};

}  // namespace pam::services
