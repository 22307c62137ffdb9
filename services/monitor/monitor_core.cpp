#include "services/monitor/monitor_core.hpp"

#include <cmath>
#include <cstdio>

namespace pam::services {

MonitorCore::MonitorCore(const config::Experiment& e, std::string dir, bool traces, double trace_period)
    : e_(e),
      dir_(std::move(dir)),
      traces_(traces),
      stride_(io::trace_stride(trace_period, e.trial.period)),
      samples_(e.trial.samples()),
      acc_(e.metrics_params()) {}

std::optional<math::IterationMetrics> MonitorCore::add(const TelemetrySample& s) {
  if (s.sample == 0) {  // a new iteration, or a rerun of one
    iteration_ = s.iteration;
    expected_ = 0;
    complete_ = false;
    acc_.begin(s.iteration);
    if (traces_) {
      trace_.reset();
      trace_ = std::make_unique<io::TraceWriter>(dir_ + "/iteration_" + std::to_string(s.iteration) + ".csv");
    }
  }
  if (s.iteration != iteration_ || complete_) return std::nullopt;  // joined mid-iteration
  if (s.sample != expected_) {
    ++gaps_;
    complete_ = true;  // this iteration's figures cannot be recomputed; wait for the next
    trace_.reset();
    return std::nullopt;
  }
  acc_.add({s.row.t, s.row.e1, s.row.s, s.row.s_phi, s.row.u, s.clipped, s.fault});
  if (trace_ && s.sample % stride_ == 0) trace_->write(s.row);
  ++expected_;
  if (expected_ < samples_) return std::nullopt;
  complete_ = true;
  if (trace_) {
    trace_->close();
    trace_.reset();
  }
  const math::IterationMetrics m = acc_.result();
  rows_[m.iteration] = m;
  write_summary();
  if (reported_.count(m.iteration)) write_unverified();  // recomputed after all: no longer unverified
  return m;
}

std::optional<std::string> MonitorCore::reported(const math::IterationMetrics& m) {
  reported_[m.iteration] = m;
  const auto it = rows_.find(m.iteration);
  if (it == rows_.end()) {
    write_summary();  // a late monitor fills in from what the controller reported
    write_unverified();
    return std::nullopt;
  }
  const auto& r = it->second;
  if (io::summary_row(r) != io::summary_row(m))
    return "iteration " + std::to_string(m.iteration) + ": the controller reported '" + io::summary_row(m) +
           "' but the wire gives '" + io::summary_row(r) + "'";
  return std::nullopt;
}

void MonitorCore::write_unverified() {
  std::string text;
  for (const auto& [k, m] : reported_)
    if (!rows_.count(k))
      text += "iteration " + std::to_string(k) +
              ": the row in summary.csv is the controller's report; the monitor missed telemetry of it\n";
  const std::string path = dir_ + "/summary_unverified.txt";
  if (text.empty()) {
    std::remove(path.c_str());
    return;
  }
  if (std::FILE* f = std::fopen(path.c_str(), "w")) {
    std::fputs(text.c_str(), f);
    std::fclose(f);
  }
}

void MonitorCore::write_summary() {
  std::map<std::uint32_t, math::IterationMetrics> all = reported_;
  for (const auto& [k, m] : rows_) all[k] = m;
  std::vector<math::IterationMetrics> v;
  for (const auto& [k, m] : all) v.push_back(m);
  io::write_summary_csv(dir_ + "/summary.csv", v);
}

}  // namespace pam::services
