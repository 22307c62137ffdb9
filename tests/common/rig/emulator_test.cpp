// The rig emulator's core: the model integrated at the internal step equals PamPlant stepped with
// the same substeps; the sensor is quantised and noisy within its bounds; writes are recorded and
// checked against the valve range; the module's watchdog applies the safe values; faults; addresses.
#include "rig/emulator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "config/experiment.hpp"
#include "rig/module_safety.hpp"
#include "rig/register_codec.hpp"

namespace pam::rig {
namespace {

config::Experiment emulator_experiment() {
  config::Experiment e;
  e.trial.period = 0.005;
  return e;
}

double read_angle(const EmulatorCore& c, const config::GatewaySpec& g) {
  std::uint16_t r[2];
  EXPECT_TRUE(c.read_input(g.angle_register, r, 2));
  return decode_angle(r, g).angle;
}

void write_volts(EmulatorCore& c, const config::GatewaySpec& g, double l, double r, double now) {
  const std::uint16_t v[2] = {volts_to_counts(l, g), volts_to_counts(r, g)};
  ASSERT_TRUE(c.write_holding(g.valve_l_register, v, 2, now));
}

TEST(EmulatorCore, ModelMatchesPamPlantAtTheSameStep) {
  const auto e = emulator_experiment();
  EmulatorOptions o;
  o.noise = 0.0;
  o.x1_start = 0.7;
  EmulatorCore c(emulator_setup(e), o);
  math::PlantParams p = e.plant;
  p.substeps = 50;  // 5 ms / 0.1 ms
  p.initial_state.x1 = 0.7;
  p.initial_state.x1_spread = 0.0;
  p.initial_state.x2 = 0.0;
  p.initial_state.x2_spread = 0.0;
  math::PamPlant plant(p);
  plant.reset(e.trial.seed, 0);
  // The valve setpoints as written, to the count, so both see the same voltages.
  const auto& g = e.gateway;
  for (int k = 0; k < 200; ++k) {
    const double l = counts_to_volts(volts_to_counts(2.5 + std::sin(0.05 * k), g), g);
    const double r = counts_to_volts(volts_to_counts(2.5 - std::sin(0.05 * k), g), g);
    write_volts(c, g, l, r, 0.005 * k);
    plant.step(l, r, 0.005, static_cast<std::uint64_t>(k));
    c.advance(0.005 * (k + 1));
  }
  EXPECT_NEAR(c.state().x1, plant.state().x1, 1e-9);
  EXPECT_NEAR(c.state().x2, plant.state().x2, 1e-8);
  EXPECT_GT(std::abs(c.state().x1 - 0.7), 0.01);  // it moved
}

TEST(EmulatorCore, SensorIsQuantisedAndNoisyWithinItsBounds) {
  auto e = emulator_experiment();
  EmulatorOptions o;
  o.noise = 0.002;
  EmulatorCore c(emulator_setup(e), o);
  const auto& g = e.gateway;
  double worst = 0.0, sum = 0.0;
  int n = 0;
  std::uint16_t last_seq = 0;
  for (int k = 1; k <= 500; ++k) {
    write_volts(c, g, 2.5, 2.5, 0.001 * k);
    c.advance(0.001 * k);
    const double a = read_angle(c, g);
    const double q = a / g.angle_radians_per_count;
    EXPECT_NEAR(q, std::round(q), 1e-6);  // whole counts
    worst = std::max(worst, std::abs(a - c.state().x1));
    sum += a - c.state().x1;
    ++n;
    std::uint16_t seq;
    ASSERT_TRUE(c.read_input(g.sequence_register, &seq, 1));
    EXPECT_NE(seq, last_seq);  // one sensor update per ms
    last_seq = seq;
  }
  // Noise <= 2 mrad plus half a count (0.77 mrad), and it is not all zero.
  EXPECT_LE(worst, 0.002 + 0.5 * g.angle_radians_per_count + 1e-6);
  EXPECT_GT(worst, 0.0008);
  EXPECT_LT(std::abs(sum / n), 0.0006);
}

TEST(EmulatorCore, RecordsWritesFlagsOutOfRangeAndWatchdogGoesSafe) {
  auto e = emulator_experiment();
  EmulatorOptions o;
  o.watchdog = 0.1;
  EmulatorCore c(emulator_setup(e), o);
  const auto& g = e.gateway;
  EXPECT_TRUE(c.outputs_safe());
  write_volts(c, g, 4.0, 1.0, 0.0);
  EXPECT_FALSE(c.outputs_safe());
  EXPECT_NEAR(c.u_l(), 4.0, 1e-3);
  const std::uint16_t too_high[2] = {65535, 0};  // 20 V > valves.v_max
  ASSERT_TRUE(c.write_holding(g.valve_l_register, too_high, 2, 0.05));
  EXPECT_EQ(c.out_of_range_writes(), 1u);
  c.advance(0.149);
  EXPECT_FALSE(c.outputs_safe());
  c.advance(0.151);
  EXPECT_TRUE(c.outputs_safe());
  EXPECT_EQ(c.watchdog_trips(), 1u);
  EXPECT_NEAR(c.u_l(), safe_volts(e.gateway, e.plant.pam.u_o),
              1e-3);  // no safe-value registers: gateway.safe_output's (vent: 0 V)
  EXPECT_NEAR(c.u_r(), safe_volts(e.gateway, e.plant.pam.u_o), 1e-3);
  const auto rec = c.record();
  ASSERT_EQ(rec.size(), 3u);
  EXPECT_TRUE(rec[0].in_range);
  EXPECT_FALSE(rec[1].in_range);
  EXPECT_TRUE(rec[2].by_watchdog);
  EXPECT_NEAR(rec[2].t, 0.151, 1e-9);
  EXPECT_FALSE(c.take_events().empty());
}

TEST(EmulatorCore, IllegalAddressesAreRefused) {
  auto e = emulator_experiment();
  EmulatorCore c(emulator_setup(e), {});
  std::uint16_t r[4];
  EXPECT_FALSE(c.read_input(50, r, 1));
  EXPECT_FALSE(c.read_holding(c.holding_count(), r, 1));
  EXPECT_FALSE(c.write_holding(-1, r, 1, 0.0));
  EXPECT_TRUE(c.read_input(0, r, 3));
}

TEST(EmulatorCore, FaultsShowInTheInputImage) {
  auto e = emulator_experiment();
  EmulatorOptions o;
  o.noise = 0.0;
  o.x1_start = 0.5;
  EmulatorCore c(emulator_setup(e), o);
  const auto& g = e.gateway;
  write_volts(c, g, 2.5, 2.5, 0.0);
  c.advance(0.01);
  const double a0 = read_angle(c, g);
  EXPECT_NEAR(a0, c.state().x1, 0.001);
  // By the control register, as a test or an operator would: jump 300 mrad.
  const std::uint16_t jump[2] = {static_cast<std::uint16_t>(EmuFault::Jump), 300};
  ASSERT_TRUE(c.write_holding(o.control_register, jump, 2, 0.01));
  EXPECT_EQ(c.fault(), EmuFault::Jump);
  EXPECT_NEAR(read_angle(c, g) - c.state().x1, 0.3, 0.001);
  c.set_fault(EmuFault::Nan, 0, 0.01);
  EXPECT_TRUE(std::isnan(read_angle(c, g)));
  c.set_fault(EmuFault::OutOfRange, 0, 0.01);
  EXPECT_GT(read_angle(c, g), g.angle_max);
  // Stuck: the angle freezes, the counter goes on. Stale: both freeze.
  c.set_fault(EmuFault::None, 0, 0.01);
  c.set_fault(EmuFault::Stuck, 0, 0.01);
  std::uint16_t s1, s2;
  c.read_input(g.sequence_register, &s1, 1);
  const double stuck = read_angle(c, g);
  write_volts(c, g, 6.0, 0.0, 0.01);  // push it
  c.advance(0.2);
  EXPECT_EQ(read_angle(c, g), stuck);
  EXPECT_GT(std::abs(c.state().x1 - stuck), 0.002);
  c.read_input(g.sequence_register, &s2, 1);
  EXPECT_NE(s1, s2);
  c.set_fault(EmuFault::Stale, 0, 0.2);
  c.read_input(g.sequence_register, &s1, 1);
  c.advance(0.3);
  c.read_input(g.sequence_register, &s2, 1);
  EXPECT_EQ(s1, s2);
  const std::uint16_t bad[1] = {99};
  EXPECT_FALSE(c.write_holding(o.control_register, bad, 1, 0.3));
  EXPECT_THROW(emu_fault_from_name("melted"), std::invalid_argument);
  EXPECT_EQ(emu_fault_from_name("out-of-range"), EmuFault::OutOfRange);
}

}  // namespace
}  // namespace pam::rig
