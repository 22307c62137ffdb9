// pam-sim: runs N iterations of one or more laws on the simulated plant, in one process, with no
// DDS. Writes DIR/summary.csv and DIR/iteration_K.csv (DIR/<law>/... when several laws run) and
// prints a progress line per iteration and the summary table. Reads and writes no topics.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "config/experiment.hpp"

namespace pam::services {

struct SimOptions {
  std::string config_file;             // --config
  std::vector<std::string> laws;       // --law (one, "paper" or "all"); empty = the file's law.name
  std::vector<std::string> overrides;  // --set key=value, then --iterations/--seed/--period
  std::string out_dir = "runs/sim";    // --out
  bool traces = true;                  // --no-traces turns them off
  double trace_period = 1e-3;          // --trace-period: a trace row every this many seconds (0: every sample)
  bool quiet = false;                  // --quiet: no progress lines
};

enum ExitCode { kOk = 0, kError = 1, kConfigError = 2, kDiverged = 3 };

// Parses argv into options (CLI11). Returns false and sets exit_code when the program should end
// (help, --print-config, --list-laws, a bad flag).
bool parse_sim_options(int argc, char** argv, SimOptions& options, int& exit_code);

// Loads the file, applies the overrides and validates: one experiment per law. Throws ConfigError.
std::vector<config::Experiment> make_experiments(const SimOptions& options);

// Runs everything; the printed output goes to out. Returns an ExitCode.
int run_sim(const SimOptions& options, std::ostream& out, std::ostream& err);

}  // namespace pam::services
