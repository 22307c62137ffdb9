// Cross-key validation of an experiment and the reference it describes.
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <utility>

#include "config/backend_config.hpp"
#include "config/experiment_config.hpp"
#include "config/law_config.hpp"
#include "config/schema.hpp"
#include "io/reference_csv.hpp"
#include "math/law_factory.hpp"
#include "util/cpu_list.hpp"

namespace pam::config {

using namespace schema_detail;

namespace {

// This machine's memory in bytes and where the figure comes from: the physical RAM, or the
// cgroup's memory.max when that is smaller (a container).
std::pair<double, std::string> machine_memory() {
  double bytes = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  std::string what = "RAM";
  std::ifstream cg("/sys/fs/cgroup/memory.max");
  std::string v;
  if (cg >> v && v != "max") {
    char* end = nullptr;
    const double c = std::strtod(v.c_str(), &end);
    if (end && *end == '\0' && c > 0 && (!(bytes > 0) || c < bytes)) bytes = c, what = "memory (cgroup memory.max)";
  }
  if (!(bytes > 0)) bytes = 8.0 * 1024 * 1024 * 1024, what = "memory (unknown: 8 GiB assumed)";
  return {bytes, what};
}

// The estimate for a sample count (a double: it may be beyond any integer type) and a width.
MemoryEstimate estimate(double samples, int width, std::uint32_t iterations) {
  MemoryEstimate m;
  m.samples = samples <= static_cast<double>(kMaxSamples) ? static_cast<std::uint64_t>(samples) : kMaxSamples;
  m.width = width;
  m.profile_bytes = samples * width * static_cast<double>(sizeof(double));
  // The summary rows: the controller's and pam-sim's lists of IterationMetrics (pam-sim's results
  // beside), the monitor's two maps of them; kRowBytes per iteration each, generously.
  const double rows = static_cast<double>(iterations) * static_cast<double>(kRowBytes);
  m.controller_bytes = 3 * m.profile_bytes + rows;
  m.memory_bytes = 3 * m.profile_bytes;
  m.sim_bytes = 2 * m.profile_bytes + 2 * rows;
  m.total_bytes = m.controller_bytes + m.memory_bytes + 2 * rows;  // + the monitor's rows
  const auto [machine, what] = machine_memory();
  m.limit_bytes = machine / 2;
  m.limit_source = "half of this machine's " + format_bytes(machine) + " of " + what;
  return m;
}

int law_width(const Experiment& e) {
  try {
    return math::make_law(e.law)->profile_width();
  } catch (const std::exception& ex) {
    fail("law.name", math::law_name(e.law.kind), std::string("the law cannot be made: ") + ex.what());
  }
}

// Refuses a trial whose sample count does not fit (checked before it is computed) or whose
// memory estimate is above the limit.
void check_size(const Experiment& e) {
  const double samples = e.trial.duration / e.trial.period;
  const MemoryEstimate m = estimate(samples, law_width(e), e.trial.iterations);
  const std::string need = "the experiment would need about " + format_bytes(m.total_bytes) +
                           " of memory (a profile of " + fmt(samples) + " samples x " + std::to_string(m.width) +
                           " values = " + format_bytes(m.profile_bytes) +
                           "; pam-controller and pam-memory hold 3 profiles each), and the limit is " +
                           format_bytes(m.limit_bytes) + " (" + m.limit_source + ")";
  if (!(samples <= static_cast<double>(kMaxSamples)))
    fail("trial.duration", fmt(e.trial.duration),
         "gives " + fmt(samples) + " samples of trial.period = " + fmt(e.trial.period) +
             " s, above the most an iteration may have, " + std::to_string(kMaxSamples) + "; " + need);
  if (m.total_bytes > m.limit_bytes)
    fail("trial.duration", fmt(e.trial.duration),
         "too big: " + need + "; shorten trial.duration, lengthen trial.period or use fewer fuzzy sets");
}

}  // namespace

std::string format_bytes(double b) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (b >= 1024.0 && u < 6) b /= 1024.0, ++u;
  char buf[64];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", b, units[u]);
  return buf;
}

std::string MemoryEstimate::text() const {
  return "memory estimate: a profile of " + std::to_string(samples) + " samples x " + std::to_string(width) +
         " values = " + format_bytes(profile_bytes) + "; pam-controller ~" + format_bytes(controller_bytes) +
         ", pam-memory ~" + format_bytes(memory_bytes) + ", pam-sim ~" + format_bytes(sim_bytes) +
         "; the services on one host ~" + format_bytes(total_bytes) + " (limit " + format_bytes(limit_bytes) + ": " +
         limit_source + ")";
}

MemoryEstimate memory_estimate(const Experiment& e) {
  return estimate(static_cast<double>(e.trial.samples()), law_width(e), e.trial.iterations);
}

void validate(Experiment& e) {
  // Each law's own cross-key checks first (its row in keys_law.cpp's law table), every law's, as every
  // law's keys are set: the law's width below needs its parameters checked.
  for (const LawConfig& law : law_configs())
    if (law.check) law.check(e);
  // The sample count, before samples() computes it (the law's width needs the centres checked).
  if (!(e.trial.duration / e.trial.period <= static_cast<double>(kMaxSamples))) check_size(e);
  const std::uint64_t n = e.trial.samples();
  if (n < 2 || std::abs(static_cast<double>(n) * e.trial.period - e.trial.duration) > 1e-9 * e.trial.duration)
    fail("trial.duration", fmt(e.trial.duration),
         "must be a whole multiple (at least 2) of trial.period = " + fmt(e.trial.period) + " s");
  if (!(e.plant.valves.v_min < e.plant.valves.v_max))
    fail("valves.v_min", fmt(e.plant.valves.v_min), "must be below valves.v_max = " + fmt(e.plant.valves.v_max));
  if (e.plant.pam.u_o < e.plant.valves.v_min || e.plant.pam.u_o > e.plant.valves.v_max)
    fail("valves.u_o", fmt(e.plant.pam.u_o),
         "the preload must lie in [valves.v_min, valves.v_max] = [" + fmt(e.plant.valves.v_min) + ", " +
             fmt(e.plant.valves.v_max) + "] V (it is the safe output)");
  if (e.rig.size() > 64)
    fail("rig", e.rig.substr(0, 20) + "...", "at most 64 characters (it becomes part of topic names)");
  // [A-Za-z0-9_]+: topic names pam/<rig>/... that every DDS vendor and ROS 2 accept (Cyclone DDS
  // refuses a '-'). A lineage stored under a former name with '-' is still found (MemoryServer::open).
  if (e.rig.empty() ||
      e.rig.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") != std::string::npos) {
    std::string hint = e.rig;
    for (char& c : hint)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    fail("rig", e.rig,
         "must be a non-empty name of letters, digits and '_' (it becomes part of topic names, and DDS vendors such as "
         "Cyclone DDS and ROS 2 refuse '-' there)" +
             (hint.empty()
                  ? std::string()
                  : ", e.g. '" + hint + "' (a lineage learned under '" + e.rig + "' is found under the new name)"));
  }
  try {
    (void)util::parse_cpu_list(e.plant_service.realtime_cpus, 4096);
  } catch (const std::invalid_argument& err) {
    fail("plant.realtime_cpus", e.plant_service.realtime_cpus, err.what());
  }
  if (e.controller_service.realtime_cpus != "plant") {
    try {
      (void)util::parse_cpu_list(e.controller_service.realtime_cpus, 4096);
    } catch (const std::invalid_argument& err) {
      fail("controller.realtime_cpus", e.controller_service.realtime_cpus,
           std::string(err.what()) + "; or plant, as plant.realtime_cpus");
    }
  }
  if (e.reference.kind == "csv" && e.reference.file.empty())
    fail("reference.file", "", "reference.kind is csv, so a trajectory file is required");
  // The plant backend's own cross-key checks (its row in keys_plant.cpp's backend table).
  if (const BackendConfig* b = find_backend_config(e.plant_service.backend); b && b->check) b->check(e);
  // The values each law shares with the trial, the valves and the other laws' keys (its row).
  for (const LawConfig& law : law_configs())
    if (law.share) law.share(e);
  // Last, when every key is known good: refuse what cannot fit in memory before anything allocates.
  check_size(e);
  if (e.reference.kind == "csv") {
    const auto ref = make_reference(e);
    (void)ref;
  }
}

std::unique_ptr<math::Reference> make_reference(const Experiment& e) {
  if (e.reference.kind == "cosine")
    return std::make_unique<math::CosineReference>(e.reference.amplitude, e.reference.period, e.reference.offset);
  try {
    auto table = io::load_reference_csv(e.reference.file);
    if (table->start_time() > 0.0 || table->end_time() < e.trial.duration - e.trial.period)
      fail("reference.file", e.reference.file,
           "the trajectory covers [" + fmt(table->start_time()) + ", " + fmt(table->end_time()) +
               "] s but the trial needs [0, " + fmt(e.trial.duration - e.trial.period) + "] s");
    return table;
  } catch (const io::CsvError& ex) {
    fail("reference.file", e.reference.file, ex.what());
  }
}

}  // namespace pam::config
