// The long-run benchmark of issue 9: many iterations of one experiment in pam-sim's runner (the same
// SimRunner the distributed run is compared with), one table per configuration and seed, and the
// robust-learning targets checked on the run:
//   every iteration J < b_s/2; from iteration 6 on J < b_s/10, rms u <= 0.35 V, max|u| <= 2 V,
//   clipped valve samples <= 10, max|e1| after the settle time <= 0.01 rad; no upward trend
//   (mean J over the last 105 iterations <= 1.2 x the mean over iterations 36-135).
//   long_run_bench --config FILE [--set k=v]... [--iterations N] [--seeds 1-10] [--csv DIR]
// Prints figures; exits 0 whatever they are (it is a benchmark, not a test): the verdict is in the
// output ("targets: met" or "targets: NOT met (...)"), and tests/bench/long_run.sh collects it.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "math/law_factory.hpp"
#include "sim/sim_runner.hpp"

namespace {

using pam::math::IterationMetrics;

class Collect final : public pam::sim::SimSink {
 public:
  void end_iteration(const pam::sim::IterationResult& r) override { rows.push_back(r.metrics); }
  std::vector<IterationMetrics> rows;
};

struct Targets {
  double b_s;
  std::string failures;
  void check(bool ok, const std::string& what) {
    if (!ok) failures += (failures.empty() ? "" : "; ") + what;
  }
};

double mean_j(const std::vector<IterationMetrics>& rows, std::size_t first, std::size_t last) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = first; i <= last && i <= rows.size(); ++i, ++n) sum += rows[i - 1].J;
  return n ? sum / static_cast<double>(n) : NAN;
}

std::vector<std::uint64_t> parse_seeds(const std::string& text) {
  std::vector<std::uint64_t> out;
  const auto dash = text.find('-');
  if (dash == std::string::npos) {
    out.push_back(std::stoull(text));
  } else {
    for (std::uint64_t s = std::stoull(text.substr(0, dash)); s <= std::stoull(text.substr(dash + 1)); ++s)
      out.push_back(s);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pam;
  CLI::App app{"long_run_bench: many iterations of one experiment in pam-sim's runner, with the targets of issue 9"};
  std::string config_file, seeds_text = "1", csv_dir, label;
  std::vector<std::string> sets;
  std::uint32_t iterations = 1000;
  app.add_option("--config", config_file, "experiment file (default: the built-in Section V)");
  app.add_option("--set", sets, "override a key (repeatable)");
  app.add_option("--iterations", iterations, "iterations per seed")->capture_default_str();
  app.add_option("--seeds", seeds_text, "a seed or a range a-b")->capture_default_str();
  app.add_option("--csv", csv_dir, "write summary_<label>_seed<S>.csv there");
  app.add_option("--label", label, "name of this configuration in the output");
  bool brief = false;
  app.add_flag("--brief", brief, "per seed one line (worst figures and the verdict), not the table");
  CLI11_PARSE(app, argc, argv);

  std::vector<std::uint64_t> seeds;
  try {
    seeds = parse_seeds(seeds_text);
  } catch (const std::exception&) {
    std::fprintf(stderr, "long_run_bench: --seeds expects N or A-B, got '%s'\n", seeds_text.c_str());
    return 2;
  }
  if (label.empty()) label = config_file.empty() ? "defaults" : config_file;
  std::vector<std::string> all = sets;
  all.push_back("trial.iterations=" + std::to_string(iterations));

  const std::vector<std::uint32_t> shown = {1, 2, 5, 6, 10, 50, 100, 200, 500, 1000};
  int failed_seeds = 0;
  // Worst over every seed, from iteration 6 on.
  double all_J = 0, all_u = 0, all_rms = 0, all_e1 = 0, all_J1 = 0, all_ratio = 0;
  std::uint64_t all_clip = 0;
  for (std::uint64_t seed : seeds) {
    config::Experiment e;
    try {
      std::vector<std::string> s = all;
      s.push_back("trial.seed=" + std::to_string(seed));
      e = config::load_experiment(config_file, s);
    } catch (const config::ConfigError& ex) {
      std::fprintf(stderr, "long_run_bench: %s\n", ex.what());
      return 2;
    }
    const auto reference = config::make_reference(e);
    const auto law = math::make_law(e.law);
    sim::SimRunner runner(e.plant, *law, *reference, e.trial, e.metrics_params());
    Collect sink;
    const auto t0 = std::chrono::steady_clock::now();
    const auto results = runner.run(&sink);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto& rows = sink.rows;
    const double b_s = e.law.adaptive.b_s;

    if (!brief) {
      std::printf("\n== %s, seed %llu: %zu iterations of %g s at Ts = %g s in %.1f s%s\n", label.c_str(),
                  static_cast<unsigned long long>(seed), rows.size(), e.trial.duration, e.trial.period, secs,
                  results.size() < iterations ? "  (DIVERGED: stopped early)" : "");
      std::printf("%6s %11s %13s %9s %9s %8s\n", "iter", "J", "max|e1|>2s", "max|u|", "rms u", "clipped");
    }
    for (std::uint32_t k : shown) {
      if (brief || k > rows.size()) break;
      const auto& m = rows[k - 1];
      std::printf("%6u %11.5f %13.6f %9.4f %9.4f %8llu\n", k, m.J, m.max_abs_e1_after_settle, m.max_abs_u, m.rms_u,
                  static_cast<unsigned long long>(m.valve_clipped_samples));
    }
    if (!brief && rows.size() != shown.back() && std::find(shown.begin(), shown.end(), rows.size()) == shown.end()) {
      const auto& m = rows.back();
      std::printf("%6u %11.5f %13.6f %9.4f %9.4f %8llu\n", m.iteration, m.J, m.max_abs_e1_after_settle, m.max_abs_u,
                  m.rms_u, static_cast<unsigned long long>(m.valve_clipped_samples));
    }
    // Worst over the run, and from iteration 6 on.
    double J_all = 0, J6 = 0, u6 = 0, rms6 = 0, e16 = 0;
    std::uint64_t clip6 = 0;
    std::uint32_t J6_at = 0, u6_at = 0, rms6_at = 0;
    for (const auto& m : rows) {
      J_all = std::max(J_all, m.J);
      if (m.iteration < 6) continue;
      if (m.J > J6) J6 = m.J, J6_at = m.iteration;
      if (m.max_abs_u > u6) u6 = m.max_abs_u, u6_at = m.iteration;
      if (m.rms_u > rms6) rms6 = m.rms_u, rms6_at = m.iteration;
      e16 = std::max(e16, m.max_abs_e1_after_settle);
      clip6 = std::max(clip6, m.valve_clipped_samples);
    }
    if (brief) std::printf("seed %2llu: ", static_cast<unsigned long long>(seed));
    std::printf(
        "worst: J %.5f (all iterations); from iteration 6: J %.5f (it. %u), max|u| %.4f (it. %u), "
        "rms u %.4f (it. %u), max|e1|>2s %.6f, clipped %llu%s",
        J_all, J6, J6_at, u6, u6_at, rms6, rms6_at, e16, static_cast<unsigned long long>(clip6), brief ? "" : "\n");
    Targets t{b_s, ""};
    t.check(rows.size() == iterations, "diverged");
    t.check(J_all < b_s / 2, "J >= b_s/2");
    t.check(J6 < b_s / 10, "J >= b_s/10 after 5");
    t.check(rms6 <= 0.35, "rms u > 0.35");
    t.check(u6 <= 2.0, "max|u| > 2");
    t.check(clip6 <= 10, "clipped > 10");
    t.check(e16 <= 0.01, "max|e1| > 0.01");
    double ratio = NAN;
    if (rows.size() >= 1000) {
      ratio = mean_j(rows, rows.size() - 104, rows.size()) / mean_j(rows, 36, 135);
      if (!brief)
        std::printf("trend: mean J over %zu-%zu / mean J over 36-135 = %.3f\n", rows.size() - 104, rows.size(), ratio);
      t.check(ratio <= 1.2, "upward trend");
    } else if (rows.size() >= 100) {
      // Shorter runs: the last fifth against the second fifth.
      const std::size_t f = rows.size() / 5;
      ratio = mean_j(rows, rows.size() - f + 1, rows.size()) / mean_j(rows, f + 1, 2 * f);
      if (!brief) std::printf("trend: mean J over the last fifth / the second fifth = %.3f\n", ratio);
      t.check(ratio <= 1.2, "upward trend");
    }
    if (brief) std::printf(", trend %.3f; ", ratio);
    std::printf("targets: %s\n", t.failures.empty() ? "met" : ("NOT met (" + t.failures + ")").c_str());
    if (!t.failures.empty()) ++failed_seeds;
    all_J = std::max(all_J, J6);
    all_J1 = std::max(all_J1, J_all);
    all_u = std::max(all_u, u6);
    all_rms = std::max(all_rms, rms6);
    all_e1 = std::max(all_e1, e16);
    all_clip = std::max(all_clip, clip6);
    if (std::isfinite(ratio)) all_ratio = std::max(all_ratio, ratio);
    if (!csv_dir.empty()) {
      std::ofstream f(csv_dir + "/summary_" + label + "_seed" + std::to_string(seed) + ".csv");
      f << "iteration,J,max_abs_e1_after_settle,max_abs_u,rms_u,valve_clipped_samples\n";
      for (const auto& m : rows)
        f << m.iteration << ',' << m.J << ',' << m.max_abs_e1_after_settle << ',' << m.max_abs_u << ',' << m.rms_u
          << ',' << m.valve_clipped_samples << '\n';
    }
  }
  if (seeds.size() > 1)
    std::printf(
        "\n== %s, seeds %s: worst J %.5f; from iteration 6: J %.5f, max|u| %.4f, rms u %.4f, "
        "max|e1|>2s %.6f, clipped %llu, trend %.3f; targets met for %zu of %zu seeds\n",
        label.c_str(), seeds_text.c_str(), all_J1, all_J, all_u, all_rms, all_e1,
        static_cast<unsigned long long>(all_clip), all_ratio, seeds.size() - failed_seeds, seeds.size());
  return 0;
}
