#include "services/sim/sim_cli.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "config/experiment_config.hpp"
#include "io/run_files.hpp"
#include "math/law_factory.hpp"
#include "sim/sim_runner.hpp"
#include "util/clock.hpp"
#include "util/version.hpp"

namespace pam::services {

namespace fs = std::filesystem;

bool parse_sim_options(int argc, char** argv, SimOptions& o, int& exit_code) {
  CLI::App app{"pam-sim: the paper's Section V experiment in one process (no DDS)"};
  app.set_version_flag("--version", util::version_text("pam-sim"));
  std::string law, iterations, seed, period;
  bool print_config = false, no_traces = false, list_laws = false, check_config = false;
  // "blf | unconstrained | fixed-layer | pd-ilc | paper (blf, unconstrained, fixed-layer) | all"
  std::string law_help, paper_help;
  for (const auto& name : math::law_names()) law_help += name + " | ";
  for (const auto& name : math::paper_law_names()) paper_help += (paper_help.empty() ? "" : ", ") + name;
  law_help += "paper (" + paper_help + ") | all";
  app.add_option("--config", o.config_file, "YAML experiment file (defaults: Section V)");
  app.add_option("--law", law, law_help);
  app.add_option("--iterations", iterations, "number of iterations (trial.iterations)");
  app.add_option("--seed", seed, "random seed (trial.seed)");
  app.add_option("--period", period, "control period in seconds (trial.period)");
  app.add_option("--set", o.overrides, "override any key: --set law.gamma1=4 (repeatable)");
  app.add_option("--out", o.out_dir, "output folder")->capture_default_str();
  app.add_flag("--no-traces", no_traces, "do not write iteration_K.csv traces");
  app.add_option("--trace-period", o.trace_period, "seconds between trace rows; 0 = every sample")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", o.quiet, "no progress line per iteration");
  app.add_flag("--print-config", print_config,
               "print every key with its value (the defaults, --config and --set applied), unit and range, and exit");
  app.add_flag("--check-config", check_config,
               "load and validate the experiment of each law, print its memory estimate, and exit (0: valid, 2: not)");
  app.add_flag("--list-laws", list_laws,
               "print the name of every law, one a line (the law registry's order), and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    exit_code = app.exit(e) == 0 ? kOk : kConfigError;
    return false;
  }
  if (list_laws) {
    for (const auto& name : math::law_names()) std::cout << name << "\n";
    exit_code = kOk;
    return false;
  }
  o.traces = !no_traces;
  if (law == "paper")
    o.laws = math::paper_law_names();
  else if (law == "all")
    o.laws = math::law_names();
  else if (!law.empty())
    o.laws = {law};
  if (!iterations.empty()) o.overrides.push_back("trial.iterations=" + iterations);
  if (!seed.empty()) o.overrides.push_back("trial.seed=" + seed);
  if (!period.empty()) o.overrides.push_back("trial.period=" + period);
  if (check_config) {
    try {
      for (const auto& e : make_experiments(o))
        std::cout << "pam-sim: the configuration of " << math::law_name(e.law.kind) << " is valid; "
                  << config::memory_estimate(e).text() << "\n";
      exit_code = kOk;
    } catch (const config::ConfigError& ex) {
      std::cerr << "pam-sim: " << ex.what() << "\n";
      exit_code = kConfigError;
    }
    return false;
  }
  if (print_config) {
    // The effective experiment: the file, then the flags and --set (one law: the first asked for).
    try {
      std::cout << config::experiment_yaml(make_experiments(o).front());
      exit_code = kOk;
    } catch (const config::ConfigError& ex) {
      std::cerr << "pam-sim: " << ex.what() << "\n";
      exit_code = kConfigError;
    }
    return false;
  }
  return true;
}

std::vector<config::Experiment> make_experiments(const SimOptions& o) {
  // Validate the file with its own law first, so an error names what the file says.
  const config::Experiment base = config::load_experiment(o.config_file, o.overrides);
  std::vector<config::Experiment> out;
  const std::vector<std::string> laws =
      o.laws.empty() ? std::vector<std::string>{math::law_name(base.law.kind)} : o.laws;
  for (const auto& law : laws) {
    config::Experiment e = base;
    config::set_value(e, "law.name", law);
    config::validate(e);
    out.push_back(e);
  }
  return out;
}

namespace {

// Writes traces and prints progress while the runner runs.
class FileSink final : public sim::SimSink {
 public:
  FileSink(std::string dir, bool traces, double trace_period, bool quiet, const config::Experiment& e,
           std::ostream& out)
      : dir_(std::move(dir)),
        traces_(traces),
        stride_(io::trace_stride(trace_period, e.trial.period)),
        quiet_(quiet),
        e_(e),
        out_(out) {}
  void begin_iteration(std::uint32_t iteration) override {
    start_ = std::chrono::steady_clock::now();
    sample_ = 0;
    if (traces_) writer_ = std::make_unique<io::TraceWriter>(dir_ + "/iteration_" + std::to_string(iteration) + ".csv");
  }
  void sample(const sim::TraceSample& row) override {
    if (writer_ && sample_ % stride_ == 0) writer_->write(row);
    ++sample_;
  }
  void end_iteration(const sim::IterationResult& r) override {
    if (writer_) {
      writer_->close();
      writer_.reset();
    }
    rows.push_back(r.metrics);
    if (quiet_) return;
    const double secs = util::seconds_since(start_);
    char buf[256];
    std::snprintf(buf, sizeof buf, "%-13s iteration %3u/%u  J=%-10.4g %s  max|e1|=%-9.4g max|u|=%-9.4g %.2f s%s\n",
                  math::law_name(e_.law.kind), r.metrics.iteration, e_.trial.iterations, r.metrics.J,
                  r.metrics.constraint_ok ? "< b_s" : ">= b_s", r.metrics.max_abs_e1, r.metrics.max_abs_u, secs,
                  r.diverged ? "  DIVERGED" : "");
    out_ << buf << std::flush;
  }
  std::vector<math::IterationMetrics> rows;

 private:
  std::string dir_;
  bool traces_;
  std::uint64_t stride_;
  std::uint64_t sample_ = 0;
  bool quiet_;
  const config::Experiment& e_;
  std::ostream& out_;
  std::unique_ptr<io::TraceWriter> writer_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

int run_sim(const SimOptions& o, std::ostream& out, std::ostream& err) {
  std::vector<config::Experiment> experiments;
  try {
    experiments = make_experiments(o);
  } catch (const config::ConfigError& ex) {
    err << "pam-sim: " << ex.what() << "\n";
    return kConfigError;
  }
  int code = kOk;
  struct Done {
    std::string law;
    std::vector<math::IterationMetrics> rows;
  };
  std::vector<Done> done;
  for (const auto& e : experiments) {
    const std::string dir = experiments.size() == 1 ? o.out_dir : o.out_dir + "/" + math::law_name(e.law.kind);
    try {
      fs::create_directories(dir);
      const auto reference = config::make_reference(e);
      const auto law = math::make_law(e.law);
      sim::SimRunner runner(e.plant, *law, *reference, e.trial, e.metrics_params());
      FileSink sink(dir, o.traces, o.trace_period, o.quiet, e, out);
      const auto t0 = std::chrono::steady_clock::now();
      const auto results = runner.run(&sink);
      const double secs = util::seconds_since(t0);
      io::write_summary_csv(dir + "/summary.csv", sink.rows);
      out << "\n"
          << math::law_name(e.law.kind) << ": " << results.size() << " iterations of " << e.trial.duration
          << " s at Ts = " << e.trial.period << " s in " << secs << " s; " << dir << "/summary.csv\n"
          << io::summary_table(sink.rows, e.law.adaptive.b_s);
      if (!results.empty() && results.back().diverged) {
        err << "pam-sim: " << math::law_name(e.law.kind) << " diverged in iteration "
            << results.back().metrics.iteration << " at t = " << results.back().diverged_at
            << " s (the state left plant.x1_limit/x2_limit); later iterations were not run\n";
        code = kDiverged;
      }
      done.push_back({math::law_name(e.law.kind), sink.rows});
    } catch (const std::exception& ex) {
      err << "pam-sim: " << ex.what() << "\n";
      return kError;
    }
  }
  if (done.size() > 1) {
    out << "\nSide by side: J = max_t |s_phi| (fixed-layer: |s_eta|), b_s = " << experiments[0].law.adaptive.b_s
        << "; and max|e1| for t >= " << experiments[0].metrics.settle_time << " s\n";
    char buf[128];
    out << " iter";
    for (const auto& d : done) {
      std::snprintf(buf, sizeof buf, " %14s J %14s e1", d.law.c_str(), d.law.c_str());
      out << buf;
    }
    out << "\n";
    std::size_t n = 0;
    for (const auto& d : done) n = std::max(n, d.rows.size());
    for (std::size_t i = 0; i < n; ++i) {
      std::snprintf(buf, sizeof buf, "%5zu", i + 1);
      out << buf;
      for (const auto& d : done) {
        if (i < d.rows.size())
          std::snprintf(buf, sizeof buf, " %16.4g %17.4g", d.rows[i].J, d.rows[i].max_abs_e1_after_settle);
        else
          std::snprintf(buf, sizeof buf, " %16s %17s", "-", "-");
        out << buf;
      }
      out << "\n";
    }
  }
  return code;
}

}  // namespace pam::services
