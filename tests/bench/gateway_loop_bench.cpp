// The gateway in the loop on a simulated clock: the law, the gateway (estimator, guard, homing)
// and the rig emulator's core in one process, so that what the real-time chain changes (sensor
// quantisation and noise, the velocity estimate, when a setpoint reaches the valves) can be
// measured over many iterations in seconds instead of minutes. Prints the summary per iteration.
//   gateway_loop_bench [--config FILE] [--set k=v]... [--timing arrival|next-tick] [--delay S]
//                      [--stall K:S:N]   (iteration K, after sample S: the host stalls N periods, as a
//                      late wake-up in real time: the valves hold the last setpoint, the samples
//                      between are skipped, their profile rows kept from the iteration before)
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "math/law_factory.hpp"
#include "math/metrics.hpp"
#include "rig/emulator.hpp"
#include "rig/gateway.hpp"
#include "sim/sim_runner.hpp"
#include "support/emulator_driver.hpp"

int main(int argc, char** argv) {
  using namespace pam;
  CLI::App app{"gateway_loop_bench: law + gateway + emulated rig on a simulated clock"};
  std::string config_file, timing = "arrival";
  std::vector<std::string> sets;
  double delay = 0.0003, noise = rig::EmulatorOptions{}.noise;
  app.add_option("--config", config_file);
  app.add_option("--set", sets);
  app.add_option("--timing", timing, "arrival: a setpoint goes out when it arrives; next-tick: at the next tick")
      ->check(CLI::IsMember({"arrival", "next-tick"}));
  app.add_option("--delay", delay, "arrival: state -> setpoint latency [s]")->capture_default_str();
  app.add_option("--noise", noise, "sensor noise amplitude [rad]")->capture_default_str();
  std::string stall;
  app.add_option("--stall", stall, "K:S:N: in iteration K after sample S the host stalls N periods");
  CLI11_PARSE(app, argc, argv);
  unsigned stall_k = 0, stall_n = 0;
  unsigned long long stall_s = 0;
  if (!stall.empty() && std::sscanf(stall.c_str(), "%u:%llu:%u", &stall_k, &stall_s, &stall_n) != 3) {
    std::fprintf(stderr, "gateway_loop_bench: --stall K:S:N, got '%s'\n", stall.c_str());
    return 2;
  }
  config::Experiment e = config::load_experiment(config_file, sets);
  rig::EmulatorOptions eo;
  eo.noise = noise;
  eo.watchdog = 1e9;
  rig::EmulatorCore core(rig::emulator_setup(e), eo);
  double clock = 0.0;
  rig::Gateway gw(rig::gateway_setup(e), std::make_unique<test::EmulatorDriver>(core, e.gateway, clock));
  gw.open(clock);
  auto law = math::make_law(e.law);
  auto ref = config::make_reference(e);
  math::MetricsAccumulator metrics(e.metrics_params());
  const std::uint64_t n = e.trial.samples();
  const auto width = static_cast<std::size_t>(law->profile_width());
  std::vector<double> prev(n * width, 0.0), next(n * width, 0.0);
  const double T = e.trial.period;
  std::printf("iter,J,ok,max_abs_e1_after_2s,rms_e1,max_abs_u,rms_u,valve_clipped_samples,homing_s\n");
  std::vector<double> js;
  double worst_J = 0.0, J6 = 0.0, u6 = 0.0;
  for (std::uint32_t k = 1; k <= e.trial.iterations; ++k) {
    gw.start_homing(clock);
    const double homing_from = clock;
    rig::HomingState h = rig::HomingState::Moving;
    while (h == rig::HomingState::Moving) {
      clock += T;
      h = gw.home(clock);
    }
    if (h != rig::HomingState::Ready) {
      std::printf("homing failed: %s\n", gw.fault().c_str());
      return 1;
    }
    const double homing_s = clock - homing_from;
    gw.begin_run(clock);
    law->begin_iteration();
    metrics.begin(k);
    math::ValveVoltages held{e.plant.pam.u_o, e.plant.pam.u_o, false};
    for (std::uint64_t i = 0; i < n; ++i) {
      if (k == stall_k && i == stall_s + 1 && stall_n > 0) {  // the stall: held setpoints, rows kept
        for (unsigned j = 0; j < stall_n && i < n; ++j, ++i) {
          std::copy(&prev[i * width], &prev[(i + 1) * width], &next[i * width]);
          clock += T;
        }
        gw.measure(clock);
        std::printf("# stall: samples %llu-%llu skipped, state then x1 %.4f x2 %.4f\n",
                    static_cast<unsigned long long>(stall_s + 1), static_cast<unsigned long long>(i - 1), gw.state().x1,
                    gw.state().x2);
        if (i >= n) break;
      }
      const double t = static_cast<double>(i) * T;
      const math::PlantState x = gw.state();  // read at this tick
      const sim::ControlSample c =
          sim::control_sample(*law, *ref, e.plant.pam, e.plant.valves, t, x, &prev[i * width], &next[i * width]);
      metrics.add(sim::metrics_sample(c));
      if (timing == "arrival") {
        gw.output(c.valves.u_l, c.valves.u_r, clock + delay);  // `delay` after the reading
        clock += T;
        gw.measure(clock);
      } else {
        clock += T;
        gw.apply(held.u_l, held.u_r, clock);  // the tick writes the command held since the last one
        held = c.valves;
      }
      if (gw.faulted()) {
        std::printf("fault: %s\n", gw.fault().c_str());
        return 1;
      }
    }
    law->end_iteration(next.data(), n);
    prev.swap(next);
    const auto m = metrics.result();
    std::printf("%u,%.4g,%d,%.4g,%.4g,%.4g,%.4g,%llu,%.3f\n", k, m.J, m.constraint_ok ? 1 : 0,
                m.max_abs_e1_after_settle, m.rms_e1, m.max_abs_u, m.rms_u,
                static_cast<unsigned long long>(m.valve_clipped_samples), homing_s);
    js.push_back(m.J);
    worst_J = std::max(worst_J, m.J);
    if (k >= 6) J6 = std::max(J6, m.J), u6 = std::max(u6, m.max_abs_u);
  }
  // The gateway targets of issue 9: every J < b_s; from iteration 6 on J < b_s/4 and max|u| <= 3 V;
  // no upward trend (mean J of the last fifth <= 1.2 x the second fifth's).
  const double b_s = e.law.adaptive.b_s;
  std::string verdict;
  auto check = [&verdict](bool ok, const char* what) {
    if (!ok) verdict += std::string(verdict.empty() ? "" : "; ") + what;
  };
  check(worst_J < b_s, "J >= b_s");
  check(J6 < b_s / 4, "J >= b_s/4 after 5");
  check(u6 <= 3.0, "max|u| > 3 after 5");
  double trend = NAN;
  if (js.size() >= 10) {
    const std::size_t f = js.size() / 5;
    double a = 0.0, b = 0.0;
    for (std::size_t i = f; i < 2 * f; ++i) a += js[i];
    for (std::size_t i = js.size() - f; i < js.size(); ++i) b += js[i];
    trend = b / a;
    check(trend <= 1.2, "upward trend");
  }
  std::printf(
      "# worst J %.4g; from iteration 6: J %.4g, max|u| %.4g; trend (mean J last fifth / second fifth) %.3f; "
      "targets: %s\n",
      worst_J, J6, u6, trend, verdict.empty() ? "met" : ("NOT met (" + verdict + ")").c_str());
  return 0;
}
