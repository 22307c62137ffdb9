#include "io/run_files.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace pam::io {

const char* const kSummaryHeader =
    "iteration,J,constraint_ok,theorem_bound_ok,max_abs_e1,max_abs_e1_after_2s,rms_e1,max_abs_u,rms_u,"
    "valve_clipped_samples";
const char* const kTraceHeader = "t,x1,x2,x1d,x2d,e1,e2,s,s_phi,u1,u2,u,u_l,u_r";

std::string summary_row(const math::IterationMetrics& m) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%u,%.9g,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%llu", m.iteration, m.J,
                m.constraint_ok ? 1 : 0, m.theorem_bound_ok ? 1 : 0, m.max_abs_e1, m.max_abs_e1_after_settle, m.rms_e1,
                m.max_abs_u, m.rms_u, static_cast<unsigned long long>(m.valve_clipped_samples));
  return buf;
}

void write_summary_csv(const std::string& path, const std::vector<math::IterationMetrics>& rows) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out << kSummaryHeader << "\n";
    for (const auto& r : rows) out << summary_row(r) << "\n";
    if (!out.flush()) throw std::runtime_error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("cannot rename " + tmp + " to " + path);
}

std::vector<math::IterationMetrics> read_summary_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string line;
  if (!std::getline(in, line) || line != kSummaryHeader)
    throw std::runtime_error(path + ": the header is not '" + std::string(kSummaryHeader) + "'");
  std::vector<math::IterationMetrics> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
    if (c.size() != 10)
      throw std::runtime_error(path + ": a row has " + std::to_string(c.size()) + " columns: " + line);
    math::IterationMetrics m;
    try {
      m.iteration = static_cast<std::uint32_t>(std::stoul(c[0]));
      m.J = std::stod(c[1]);
      m.constraint_ok = c[2] == "1";
      m.theorem_bound_ok = c[3] == "1";
      m.max_abs_e1 = std::stod(c[4]);
      m.max_abs_e1_after_settle = std::stod(c[5]);
      m.rms_e1 = std::stod(c[6]);
      m.max_abs_u = std::stod(c[7]);
      m.rms_u = std::stod(c[8]);
      m.valve_clipped_samples = std::stoull(c[9]);
    } catch (const std::exception&) {
      throw std::runtime_error(path + ": not a number in row: " + line);
    }
    if ((c[2] != "0" && c[2] != "1") || (c[3] != "0" && c[3] != "1"))
      throw std::runtime_error(path + ": booleans must be 0 or 1 in row: " + line);
    rows.push_back(m);
  }
  return rows;
}

std::string summary_table(const std::vector<math::IterationMetrics>& rows, double b_s) {
  std::ostringstream os;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%5s %10s %6s %7s %10s %10s %10s %9s %9s %8s\n", "iter", "J", "J<b_s", "thm(29)",
                "max|e1|", "max|e1|t>2", "rms e1", "max|u|", "rms u", "clipped");
  os << buf;
  for (const auto& m : rows) {
    std::snprintf(buf, sizeof buf, "%5u %10.4g %6s %7s %10.4g %10.4g %10.4g %9.4g %9.4g %8llu\n", m.iteration, m.J,
                  m.constraint_ok ? "yes" : "NO", m.theorem_bound_ok ? "yes" : "NO", m.max_abs_e1,
                  m.max_abs_e1_after_settle, m.rms_e1, m.max_abs_u, m.rms_u,
                  static_cast<unsigned long long>(m.valve_clipped_samples));
    os << buf;
  }
  std::snprintf(buf, sizeof buf,
                "(b_s = %g; J = max_t |s_phi| (fixed-layer: |s_eta|); clipped = samples with a valve clamped)\n", b_s);
  os << buf;
  return os.str();
}

std::uint64_t trace_stride(double trace_period, double period) noexcept {
  const long long n = std::llround(trace_period / period);
  return n < 1 ? 1 : static_cast<std::uint64_t>(n);
}

TraceWriter::TraceWriter(const std::string& path) : path_(path), buffer_(1 << 20) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error("cannot write trace " + path);
  std::setvbuf(f_, buffer_.data(), _IOFBF, buffer_.size());
  std::fprintf(f_, "%s\n", kTraceHeader);
}

TraceWriter::~TraceWriter() {
  if (f_) std::fclose(f_);
}

void TraceWriter::write(const sim::TraceSample& r) {
  std::fprintf(f_, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", r.t, r.x1, r.x2, r.x1d,
               r.x2d, r.e1, r.e2, r.s, r.s_phi, r.u1, r.u2, r.u, r.u_l, r.u_r);
}

void TraceWriter::close() {
  if (!f_) return;
  const bool failed = std::ferror(f_) != 0;
  const bool close_failed = std::fclose(f_) != 0;
  f_ = nullptr;
  if (failed || close_failed) throw std::runtime_error("writing trace " + path_ + " failed");
}

}  // namespace pam::io
