// The files of a run folder: summary.csv (one row per iteration) and iteration_K.csv traces,
// and the readable summary table. Shared by pam-sim and the monitor.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "math/metrics.hpp"
#include "sim/sim_runner.hpp"

namespace pam::io {

// The exact header of summary.csv.
extern const char* const kSummaryHeader;
extern const char* const kTraceHeader;

std::string summary_row(const math::IterationMetrics& m);
// Writes header and rows; throws std::runtime_error if the file cannot be written.
void write_summary_csv(const std::string& path, const std::vector<math::IterationMetrics>& rows);
// Parses a summary.csv back; throws std::runtime_error on a malformed file.
std::vector<math::IterationMetrics> read_summary_csv(const std::string& path);

// A readable table of the summary, with a header line per law when printed side by side.
std::string summary_table(const std::vector<math::IterationMetrics>& rows, double b_s);

// Samples between two trace rows for a trace period (0: every sample): pam-sim and the monitor
// thin traces alike, so their files can be compared byte for byte.
std::uint64_t trace_stride(double trace_period, double period) noexcept;

// Writes one iteration's trace, a row per sample, through a large buffer.
class TraceWriter {
 public:
  explicit TraceWriter(const std::string& path);  // throws std::runtime_error
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;
  void write(const sim::TraceSample& r);
  void close();  // throws std::runtime_error if a write failed

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  std::vector<char> buffer_;
};

}  // namespace pam::io
