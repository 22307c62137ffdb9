// Why the pointwise learning of (25)-(26) grows in the iteration domain in discrete time, measured
// against the prediction of common/math/ROBUST_LEARNING.md:
//   - the spectrum of u at iterations K1 and K2: the measured growth per iteration of each band,
//     (|U_K2| / |U_K1|)^(1/(K2-K1)), beside the predicted |T(w)| = |e^jw - 1 + G1| / |e^jw - 1 + G|,
//     G the learning's per-sample loop gain (averaged over iteration K2), G1 = Ts g1 gamma1 b_s^2;
//   - per iteration, max|u| over the first start_window seconds (the start-of-iteration spike).
//   learning_mechanism [--config F] [--set k=v]... [--k1 20] [--k2 60] [--bands 40] [--out DIR]
// Writes DIR/growth.csv (f_hz, measured, predicted, predicted_robust: with Q and leakage) and DIR/start.csv (iteration,
// max_abs_u_start, J, rms_u); prints both as tables.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "math/adaptive_ilc_law.hpp"
#include "math/law_factory.hpp"
#include "sim/sim_runner.hpp"

namespace {

using namespace pam;

class Probe final : public sim::SimSink {
 public:
  Probe(const math::AdaptiveIlcLaw& law, math::DerivedConstants c, std::uint32_t k1, std::uint32_t k2, double window)
      : law_(law), c_(c), k1_(k1), k2_(k2), window_(window) {}
  void begin_iteration(std::uint32_t k) override {
    k_ = k;
    start_max_ = 0.0;
  }
  void sample(const sim::TraceSample& r) override {
    if (r.t < window_) start_max_ = std::max(start_max_, std::abs(r.u));
    if (k_ == k1_) u1.push_back(r.u);
    if (k_ == k2_) {
      u2.push_back(r.u);
      gain_sum += law_.last_loop_gain(c_.g1 + c_.g2 * r.x1 * r.x1);
      ++gain_n;
    }
  }
  void end_iteration(const sim::IterationResult& r) override {
    start.push_back({static_cast<double>(k_), start_max_, r.metrics.J, r.metrics.rms_u});
  }
  std::vector<double> u1, u2;
  std::vector<std::array<double, 4>> start;
  double gain_sum = 0.0;
  std::size_t gain_n = 0;

 private:
  const math::AdaptiveIlcLaw& law_;
  math::DerivedConstants c_;
  std::uint32_t k1_, k2_, k_ = 0;
  double window_, start_max_ = 0.0;
};

// Power of x in each of `bands` equal bands from 0 to Nyquist (a plain DFT, bins 1..n/2).
std::vector<double> band_power(const std::vector<double>& x, int bands) {
  const std::size_t n = x.size();
  const std::size_t half = n / 2;
  std::vector<double> p(static_cast<std::size_t>(bands), 0.0);
  for (std::size_t b = 1; b <= half; ++b) {
    std::complex<double> acc = 0.0;
    const double w = 2.0 * M_PI * static_cast<double>(b) / static_cast<double>(n);
    // Rotating phasor, renormalised every 1,024 samples.
    std::complex<double> rot(1.0, 0.0);
    const std::complex<double> step(std::cos(w), -std::sin(w));
    for (std::size_t i = 0; i < n; ++i) {
      acc += x[i] * rot;
      rot *= step;
      if ((i & 1023) == 1023) rot = std::polar(1.0, -w * static_cast<double>(i + 1));
    }
    const auto band = std::min<std::size_t>(static_cast<std::size_t>(bands) - 1, (b - 1) * bands / half);
    p[band] += std::norm(acc);
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"learning_mechanism: the iteration-domain growth of the pointwise learning, measured and predicted"};
  std::string config_file, out_dir;
  std::vector<std::string> sets;
  std::uint32_t k1 = 20, k2 = 60;
  int bands = 40;
  double window = 0.05;
  app.add_option("--config", config_file);
  app.add_option("--set", sets);
  app.add_option("--k1", k1)->capture_default_str();
  app.add_option("--k2", k2)->capture_default_str();
  app.add_option("--bands", bands)->capture_default_str()->check(CLI::Range(2, 1000));
  app.add_option("--start-window", window, "seconds at the start of an iteration for max|u|")->capture_default_str();
  app.add_option("--out", out_dir, "write growth.csv and start.csv there");
  CLI11_PARSE(app, argc, argv);
  if (!(k1 >= 1 && k2 > k1)) {
    std::fprintf(stderr, "learning_mechanism: needs 1 <= --k1 < --k2\n");
    return 2;
  }
  config::Experiment e;
  try {
    sets.push_back("trial.iterations=" + std::to_string(k2));
    e = config::load_experiment(config_file, sets);
  } catch (const config::ConfigError& ex) {
    std::fprintf(stderr, "learning_mechanism: %s\n", ex.what());
    return 2;
  }
  if (e.law.kind == math::LawKind::PdIlc) {
    std::fprintf(stderr, "learning_mechanism: law.name must be one of the adaptive laws\n");
    return 2;
  }
  const auto reference = config::make_reference(e);
  const auto law = math::make_law(e.law);
  const auto& adaptive = static_cast<const math::AdaptiveIlcLaw&>(*law);
  const math::DerivedConstants c = math::derive_constants(e.plant.pam);
  Probe probe(adaptive, c, k1, k2, window);
  sim::SimRunner runner(e.plant, *law, *reference, e.trial, e.metrics_params());
  const auto results = runner.run(&probe);
  if (results.size() < k2) {
    std::fprintf(stderr, "learning_mechanism: the run stopped at iteration %zu (diverged)\n", results.size());
    return 1;
  }
  const double Ts = e.trial.period;
  const double G = probe.gain_sum / static_cast<double>(probe.gain_n);
  const double b2 = e.law.adaptive.b_s * e.law.adaptive.b_s;
  const double G1 = Ts * c.g1 * e.law.adaptive.gamma1 * (e.law.kind == math::LawKind::Blf ? b2 : 1.0);
  const auto p1 = band_power(probe.u1, bands), p2 = band_power(probe.u2, bands);
  const double nyquist = 0.5 / Ts;
  std::printf("# %s: Ts = %g s, learning loop gain G = %.4f (mean over iteration %u), G1 = %.5f\n",
              config_file.empty() ? "defaults" : config_file.c_str(), Ts, G, k2, G1);
  std::printf("# growth of u per iteration between iterations %u and %u, by band; predicted |T| at the band centre\n",
              k1, k2);
  std::printf("# frequencies above %.1f Hz are predicted to grow (1 - cos(w Ts) > (G + G1)/2)\n",
              std::acos(1.0 - (G + G1) / 2.0) / (2.0 * M_PI * Ts));
  std::printf("%10s %10s %10s %17s\n", "f_hz", "measured", "predicted", "predicted_robust");
  std::ofstream g;
  if (!out_dir.empty()) {
    g.open(out_dir + "/growth.csv");
    g << "f_hz,measured,predicted,predicted_robust\n";
  }
  for (int b = 0; b < bands; ++b) {
    const double f = (b + 0.5) * nyquist / bands;
    const std::complex<double> z = std::polar(1.0, 2.0 * M_PI * f * Ts);
    const double predicted = std::abs(z - 1.0 + G1) / std::abs(z - 1.0 + G);
    // With the robust variant: the forward-backward first-order Q (|H|^2) and the leakage.
    const auto& r = e.law.adaptive.robust;
    double q = 1.0 - r.leakage;
    if (r.q_cutoff_hz > 0.0) {
      const double a = std::exp(-2.0 * M_PI * r.q_cutoff_hz * Ts);
      q *= std::norm((1.0 - a) / (1.0 - a * std::conj(z)));
    }
    const double predicted_robust = q * predicted;
    const double measured =
        std::pow(p2[static_cast<std::size_t>(b)] / p1[static_cast<std::size_t>(b)], 1.0 / (2.0 * (k2 - k1)));
    std::printf("%10.2f %10.5f %10.5f %17.5f\n", f, measured, predicted, predicted_robust);
    if (g) g << f << ',' << measured << ',' << predicted << ',' << predicted_robust << '\n';
  }
  std::printf("\n%6s %16s %10s %10s\n", "iter", "max|u| start", "J", "rms u");
  std::ofstream s;
  if (!out_dir.empty()) {
    s.open(out_dir + "/start.csv");
    s << "iteration,max_abs_u_start,J,rms_u\n";
  }
  for (const auto& r : probe.start) {
    const auto k = static_cast<std::uint32_t>(r[0]);
    if (k == 1 || k % 10 == 0) std::printf("%6u %16.4f %10.5f %10.4f\n", k, r[1], r[2], r[3]);
    if (s) s << k << ',' << r[1] << ',' << r[2] << ',' << r[3] << '\n';
  }
  return 0;
}
