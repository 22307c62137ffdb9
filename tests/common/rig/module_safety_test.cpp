// Issue 24: the I/O module's own watchdog and safe values. The plan from the configuration (worked
// by hand: 0.2 s in counts of 0.1 s is 2; the preload 2.5 V at 3276.7 counts/V is 8192), written
// and read back through the in-process driver, the emulated module's watchdog applying those safe
// values with pam-plant gone, and each refusal (a Modbus exception, a read-back that differs)
// named by register and key.
#include "rig/module_safety.hpp"

#include <gtest/gtest.h>

#include <map>

#include "config/experiment_config.hpp"
#include "rig/emulator.hpp"
#include "rig/gateway.hpp"
#include "support/emulator_driver.hpp"

namespace pam::rig {
namespace {

config::Experiment experiment(std::vector<std::string> extra = {}) {
  std::vector<std::string> o{"plant.backend=gateway",
                             "plant.clock=realtime",
                             "trial.period=0.005",
                             "trial.duration=0.5",
                             "gateway.module_watchdog=0.2",
                             "gateway.module_watchdog_register=4096",
                             "gateway.module_watchdog_unit=0.1",
                             "gateway.safe_l_register=4098",
                             "gateway.safe_r_register=4099"};
  o.insert(o.end(), extra.begin(), extra.end());
  return config::load_experiment("", o);
}
// The module's plan for that experiment (its gateway.* and valves.u_o).
ModuleSafety plan(std::vector<std::string> extra = {}) {
  const config::Experiment e = experiment(std::move(extra));
  return module_safety(e.gateway, e.plant.pam.u_o);
}

TEST(ModuleSafety, ThePlanIsTheWatchdogInCountsAndTheOneSafeOutputOnBothOutputs) {
  const ModuleSafety s = plan({"gateway.safe_output=preload"});
  ASSERT_EQ(s.writes.size(), 3u);
  EXPECT_EQ(s.writes[0].address, 4096);
  EXPECT_EQ(s.writes[0].value, 2u);
  EXPECT_EQ(s.writes[0].key, "gateway.module_watchdog_register");
  EXPECT_EQ(s.writes[1].address, 4098);
  EXPECT_EQ(s.writes[1].value, 8192u);  // round(2.5 V * 3276.7)
  EXPECT_EQ(s.writes[2].address, 4099);
  EXPECT_EQ(s.writes[2].value, 8192u);
  EXPECT_TRUE(s.warnings.empty());
  // vent, the default: 0 V is 0 counts.
  const ModuleSafety v = plan();
  EXPECT_EQ(v.writes[1].value, 0u);
  EXPECT_EQ(safe_volts(experiment().gateway, experiment().plant.pam.u_o), 0.0);
}

TEST(ModuleSafety, NoWatchdogOrSafeValuesSetElsewhereAreWarnings) {
  const ModuleSafety s = plan({"gateway.module_watchdog=0"});
  EXPECT_EQ(s.writes.size(), 2u);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("gateway.module_watchdog is 0: the I/O module has no watchdog of its own"),
            std::string::npos);
  const ModuleSafety t = plan({"gateway.safe_l_register=-1"});
  ASSERT_EQ(t.writes.size(), 2u);
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_NE(t.warnings[0].find("gateway.safe_l_register is -1: the safe values the module's watchdog applies were set "
                               "with the module's own tool and are not checked; they must be the safe value 0 counts"),
            std::string::npos)
      << t.warnings[0];
}

TEST(ModuleSafety, AReadBackThatDiffersIsAnErrorNamingTheRegisterAndTheKey) {
  const ModuleSafety s = plan();
  std::map<int, std::uint16_t> regs;
  const std::string err = apply_module_safety(
      s,
      [&](int a, std::uint16_t v, std::string&) {
        regs[a] = a == 4098 ? static_cast<std::uint16_t>(v + 1) : v;  // a module that keeps its own value there
        return true;
      },
      [&](int a, std::uint16_t& v, std::string&) {
        v = regs[a];
        return true;
      });
  EXPECT_EQ(err,
            "reading back holding register 4098 (gateway.safe_l_register, left output: the safe value 0 counts (0 V, "
            "gateway.safe_output vent)) gave 1, not 0: the module did not take it; check gateway.safe_l_register "
            "and the module's configuration");
}

struct Module {
  config::Experiment e;
  double clock = 0.0;
  EmulatorCore core;
  Gateway gw;
  Module(config::Experiment ex, EmulatorOptions o)
      : e(std::move(ex)),
        core(emulator_setup(e), o),
        gw(gateway_setup(e), std::make_unique<test::EmulatorDriver>(core, e.gateway, clock)) {}
};

TEST(ModuleSafety, TheGatewaySetsTheModulesWatchdogWhichAppliesTheSafeValuesWithTheProcessGone) {
  EmulatorOptions factory;  // a module at its factory setting: no watchdog, so the last setpoints would stay
  Module m(experiment({"gateway.safe_output=preload"}), factory);
  EXPECT_EQ(m.core.watchdog_time(), 0.0);
  m.gw.open(0.0);
  EXPECT_NEAR(m.core.watchdog_time(), 0.2, 1e-12);
  std::uint16_t v = 0;
  ASSERT_TRUE(m.core.read_holding(4098, &v, 1));
  EXPECT_EQ(v, 8192u);
  m.clock = 0.01;
  ASSERT_TRUE(m.gw.output(4.0, 1.0, m.clock));  // the joint moves
  EXPECT_NEAR(m.core.u_l(), 4.0, 1e-3);
  // pam-plant killed: nothing writes. Just before the watchdog time the setpoints stay, just after
  // the module applies the safe values on its own.
  m.core.advance(0.209);
  EXPECT_FALSE(m.core.outputs_safe());
  m.core.advance(0.211);
  EXPECT_TRUE(m.core.outputs_safe());
  EXPECT_NEAR(m.core.u_l(), 2.5, 1e-3);
  EXPECT_NEAR(m.core.u_r(), 2.5, 1e-3);
  EXPECT_TRUE(m.core.record().back().by_watchdog);
}

TEST(ModuleSafety, AModuleThatRefusesTheWatchdogRegisterStopsTheGatewayAtOpen) {
  EmulatorOptions o;
  o.refuse_watchdog = true;
  Module m(experiment(), o);
  try {
    m.gw.open(0.0);
    FAIL() << "open() accepted a module that refused its watchdog";
  } catch (const RigError& err) {
    EXPECT_EQ(std::string(err.what())
                  .rfind("writing holding register 4096 (gateway.module_watchdog_register, the watchdog "
                         "time 0.2 s (2 counts of 0.1 s)) failed: illegal data address; check "
                         "gateway.module_watchdog_register",
                         0),
              0u)
        << err.what();
  }
}

TEST(ModuleSafetyConfig, EachGatewaySafetyErrorNamesItsKeyAndBound) {
  auto error = [](std::vector<std::string> sets) {
    try {
      std::vector<std::string> o{"plant.backend=gateway", "plant.clock=realtime", "trial.period=0.005",
                                 "trial.duration=0.5"};
      o.insert(o.end(), sets.begin(), sets.end());
      config::load_experiment("", o);
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string map = "gateway.module_watchdog_register=4096";
  EXPECT_NE(
      error({}).find("gateway.module_watchdog_register = '-1': must name the I/O module's watchdog-time register"),
      std::string::npos);
  EXPECT_EQ(error({map, "gateway.module_watchdog_unit=0.1"}), "accepted");
  EXPECT_EQ(error({"gateway.module_watchdog=0"}), "accepted");  // allowed, with a warning at every start
  EXPECT_NE(error({map, "gateway.module_watchdog_unit=0.3"})
                .find("must be a whole number (1 to 65535) of gateway.module_watchdog_unit"),
            std::string::npos);
  EXPECT_NE(
      error({map, "gateway.module_watchdog=0.01"}).find("gateway.module_watchdog = '0.01': must be at least 0.05 s"),
      std::string::npos);
  EXPECT_NE(
      error({map, "gateway.safe_l_register=0"}).find("gateway.safe_l_register = '0': is also gateway.valve_l_register"),
      std::string::npos);
  // The plant's own watchdog: at most 0.1 s (or 5 periods) on real valves.
  EXPECT_NE(error({map, "plant.watchdog=0.5"})
                .find("plant.watchdog = '0.5': real valves (plant.backend gateway) may run at most 0.1 s"),
            std::string::npos);
  EXPECT_EQ(error({map, "plant.watchdog=0.1"}), "accepted");
  // No DDS Security on real valves only when asked for.
  const std::string unsecured = error({map, "security.enabled=false"});
  EXPECT_NE(unsecured.find("security.enabled = 'false'"), std::string::npos) << unsecured;
  EXPECT_NE(unsecured.find("gateway.allow_unsecured: true"), std::string::npos) << unsecured;
  EXPECT_EQ(error({map, "security.enabled=false", "gateway.allow_unsecured=true"}), "accepted");
  // The simulated plant keeps today's bounds.
  EXPECT_EQ(error({"plant.backend=sim", "plant.clock=lockstep", "plant.watchdog=5", "security.enabled=false"}),
            "accepted");
}

}  // namespace
}  // namespace pam::rig
