// plant.backend sim_lag: the valve voltage follows a step as v(t) = u + (v0 - u) e^{-t/tau} (the
// numbers worked by hand below), the muscle is driven by v's mean over each period, valve_lag 0 is
// plant.backend sim bit for bit, the key is range-checked, and the backend runs an iteration under
// the controller through the plant service.
#include "services/plant/sim_lag_backend.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "math/pam_plant.hpp"
#include "services/common/wire.hpp"
#include "services/controller/controller_core.hpp"
#include "services/plant/backend_registry.hpp"
#include "services/plant/plant_service.hpp"
#include "services/plant/sim_backend.hpp"

namespace pam::services {
namespace {

// tau = 20 ms, T = 1 ms: T / tau = 0.05.
config::Experiment lagged(std::vector<std::string> extra = {}) {
  std::vector<std::string> o{"plant.backend=sim_lag", "plant.valve_lag=0.02", "trial.period=0.001",
                             "trial.duration=0.1"};
  o.insert(o.end(), extra.begin(), extra.end());
  return config::load_experiment("", o);
}

TEST(PlantBackendSimLag, TheValveLagIsTwentyMillisecondsByDefault) {
  EXPECT_EQ(config::load_experiment("", {}).plant_service.valve_lag, 0.02);
}

TEST(PlantBackendSimLag, AValveLagOutOfRangeIsAConfigErrorNamingTheKey) {
  for (const char* bad : {"-0.01", "1.5", "fast"}) {
    try {
      (void)config::load_experiment("", {"plant.backend=sim_lag", std::string("plant.valve_lag=") + bad});
      ADD_FAILURE() << bad << ": no error";
    } catch (const config::ConfigError& err) {
      EXPECT_EQ(err.key(), "plant.valve_lag");
      const std::string m = err.what();
      EXPECT_EQ(m.rfind(std::string("config: plant.valve_lag = '") + bad + "': ", 0), 0u) << m;
      EXPECT_NE(m.find("accepted: [0, 1]"), std::string::npos) << m;
    }
  }
}

TEST(PlantBackendSimLag, AStepReachesTheMuscleAsEToTheMinusTOverTau) {
  const config::Experiment e = lagged();
  SimLagBackend b(e);
  b.reset(1, 1);
  EXPECT_EQ(b.valve_l(), 2.5);  // at rest at the preload u_o
  EXPECT_EQ(b.valve_r(), 2.5);
  // The step: u_l 2.5 -> 6.5 V (+4), u_r 2.5 -> 0.5 V (-2), held.
  std::uint64_t n = 0;
  b.apply(6.5, 0.5, 0.001, n++);
  // t = T: 6.5 - 4 e^{-0.05} = 6.5 - 4 * 0.951229 = 2.695082; 0.5 + 2 * 0.951229 = 2.402459.
  EXPECT_NEAR(b.valve_l(), 2.695082302, 1e-9);
  EXPECT_NEAR(b.valve_r(), 2.402458849, 1e-9);
  while (n < 20) b.apply(6.5, 0.5, 0.001, n++);
  // t = tau: 63.2 % of the step, 6.5 - 4 e^{-1} = 6.5 - 4 * 0.367879 = 5.028482; 0.5 + 2 e^{-1} = 1.235759.
  EXPECT_NEAR(b.valve_l(), 5.028482235, 1e-9);
  EXPECT_NEAR(b.valve_r(), 1.235758882, 1e-9);
  while (n < 40) b.apply(6.5, 0.5, 0.001, n++);
  // t = 2 tau: 6.5 - 4 e^{-2} = 6.5 - 4 * 0.135335 = 5.958659; 0.5 + 2 e^{-2} = 0.770671.
  EXPECT_NEAR(b.valve_l(), 5.958658867, 1e-9);
  EXPECT_NEAR(b.valve_r(), 0.770670566, 1e-9);
  // A new iteration starts with the valves at rest again.
  b.reset(1, 2);
  EXPECT_EQ(b.valve_l(), 2.5);
}

TEST(PlantBackendSimLag, TheMuscleIsDrivenByTheMeanOfTheLaggedVoltageOverThePeriod) {
  const config::Experiment e = lagged();
  SimLagBackend b(e);
  math::PamPlant ref(e.plant);
  math::PamPlant instant(e.plant);
  b.reset(3, 1);
  ref.reset(3, 1);
  instant.reset(3, 1);
  // First period: (tau/T)(1 - e^{-0.05}) = 20 * 0.048771 = 0.975412, so the mean is
  // 6.5 - 4 * 0.975412 = 2.598354 V and 0.5 + 2 * 0.975412 = 2.450823 V.
  b.apply(6.5, 0.5, 0.001, 0);
  ref.step(2.598353960, 2.450823020, 0.001, 0);
  instant.step(6.5, 0.5, 0.001, 0);
  EXPECT_NEAR(b.state().x1, ref.state().x1, 1e-12);
  EXPECT_NEAR(b.state().x2, ref.state().x2, 1e-9);
  EXPECT_GT(std::abs(b.state().x2 - instant.state().x2), 1e-3);  // the lag is felt: not the instant valve
  // Then every period from where the last ended.
  const double end = std::exp(-0.05), mean = 20.0 * (1.0 - end);
  double v_l = 2.5 + (6.5 - 2.5) * (1.0 - end), v_r = 2.5 + (0.5 - 2.5) * (1.0 - end);
  for (std::uint64_t n = 1; n < 50; ++n) {
    b.apply(6.5, 0.5, 0.001, n);
    ref.step(6.5 + (v_l - 6.5) * mean, 0.5 + (v_r - 0.5) * mean, 0.001, n);
    v_l = 6.5 + (v_l - 6.5) * end;
    v_r = 0.5 + (v_r - 0.5) * end;
  }
  EXPECT_NEAR(b.state().x1, ref.state().x1, 1e-9);
  EXPECT_NEAR(b.state().x2, ref.state().x2, 1e-7);
  EXPECT_TRUE(b.state_ok());
}

TEST(PlantBackendSimLag, NoLagIsTheSimulationBitForBit) {
  const config::Experiment e = lagged({"plant.valve_lag=0"});
  SimLagBackend lag(e);
  SimBackend sim(e);
  lag.reset(7, 2);
  sim.reset(7, 2);
  for (std::uint64_t n = 0; n < 100; ++n) {
    const double u_l = 2.5 + 2.0 * std::sin(0.1 * static_cast<double>(n)), u_r = 5.0 - u_l;
    lag.apply(u_l, u_r, 0.001, n);
    sim.apply(u_l, u_r, 0.001, n);
    ASSERT_EQ(lag.state().x1, sim.state().x1) << n;
    ASSERT_EQ(lag.state().x2, sim.state().x2) << n;
  }
}

// The plant service's messages straight to the controller, as pam-controller would answer them.
struct LoopPort final : PlantPort, HealthSink {
  std::vector<msg::PlantState> states;
  msg::TrialStatus last;
  std::vector<std::string> faults;
  void send(const PlantSample& s) override {
    states.emplace_back();
    wire::to_wire(s, states.back());
  }
  void send(const PlantView& v) override { last = wire::to_wire(v); }
  HealthSink& health() override { return *this; }
  void tick(std::uint32_t) override {}
  void event(std::uint32_t, const std::string&) override {}
  void fault(std::uint32_t, const std::string& text) override { faults.push_back(text); }
};

math::IterationMetrics run_one_iteration(const config::Experiment& e, LoopPort& port) {
  const auto backend = make_backend(e);
  PlantService plant(*backend, e, port);
  ControllerCore controller(e);
  EXPECT_TRUE(plant.open(0.0));
  msg::TrialCommand start;
  start.request_id(1);
  start.action(msg::TRIAL_START);
  start.iteration(1);
  start.seed(e.trial.seed);
  plant.on_trial(wire::from_wire(start), 0.0);
  controller.begin(1);
  for (std::uint64_t n = 0; n < controller.samples(); ++n) {
    const msg::PlantState& s = port.states.back();
    EXPECT_EQ(s.sample(), n);
    const sim::ControlSample c = controller.step(n, {s.x1(), s.x2()});
    msg::ValveCommand cmd;
    cmd.session(1);
    cmd.iteration(1);
    cmd.sample(n);
    cmd.u_l(c.valves.u_l);
    cmd.u_r(c.valves.u_r);
    plant.on_command(wire::from_wire(cmd), 0.0);
  }
  plant.poll(0.0);
  return controller.finish();
}

TEST(PlantBackendSimLag, RunsAnIterationUnderTheControllerThroughThePlantService) {
  const config::Experiment e = lagged({"trial.period=0.0001"});  // 1000 samples
  ASSERT_EQ(e.trial.samples(), 1000u);
  LoopPort port;
  const math::IterationMetrics lag = run_one_iteration(e, port);
  EXPECT_EQ(port.states.size(), 1000u);
  EXPECT_EQ(port.last.state(), msg::PLANT_DONE);
  EXPECT_EQ(port.last.samples_done(), 1000u);
  EXPECT_EQ(port.last.safe_events(), 0u);
  EXPECT_EQ(port.last.dropped_commands(), 0u);
  EXPECT_TRUE(port.faults.empty());
  EXPECT_TRUE(std::isfinite(lag.rms_e1));
  EXPECT_EQ(lag.fault_samples, 0u);
  // The same iteration on plant.backend sim tracks differently: the lag is in the loop.
  config::Experiment sim = e;
  sim.plant_service.backend = "sim";
  LoopPort sim_port;
  const math::IterationMetrics instant = run_one_iteration(sim, sim_port);
  EXPECT_EQ(sim_port.last.state(), msg::PLANT_DONE);
  EXPECT_NE(lag.rms_e1, instant.rms_e1);
  EXPECT_NE(port.states.back().x1(), sim_port.states.back().x1());
}

}  // namespace
}  // namespace pam::services
