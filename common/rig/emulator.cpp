#include "rig/emulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "math/rng.hpp"
#include "rig/register_codec.hpp"

namespace pam::rig {

namespace {
constexpr auto kSensorStream = static_cast<math::RandomStream>(3);
}

const char* emu_fault_name(EmuFault f) noexcept {
  switch (f) {
    case EmuFault::None: return "none";
    case EmuFault::Stuck: return "stuck";
    case EmuFault::Dropout: return "dropout";
    case EmuFault::Delay: return "delay";
    case EmuFault::Disconnect: return "disconnect";
    case EmuFault::Jump: return "jump";
    case EmuFault::OutOfRange: return "out-of-range";
    case EmuFault::Nan: return "nan";
    case EmuFault::Stale: return "stale";
  }
  return "?";
}

EmuFault emu_fault_from_name(const std::string& name) {
  for (int i = 0; i <= 8; ++i)
    if (name == emu_fault_name(static_cast<EmuFault>(i))) return static_cast<EmuFault>(i);
  throw std::invalid_argument("unknown fault '" + name +
                              "' (none, stuck, dropout, delay, disconnect, jump, out-of-range, nan, stale)");
}

EmulatorCore::EmulatorCore(const EmulatorSetup& s, EmulatorOptions o) : s_(s), o_(o) {
  if (!(o_.step > 0.0) || !(o_.sensor_period >= o_.step) || !(o_.watchdog >= 0.0) || o_.noise < 0.0 ||
      o_.valve_lag < 0.0)
    throw std::invalid_argument("emulator: step > 0, sensor period >= step, watchdog >= 0, noise >= 0, valve lag >= 0");
  const auto& g = s_.gateway;
  const int n = angle_register_count(angle_encoding(g));
  const int holding = std::max({g.valve_l_register, g.valve_r_register, o_.control_register + 1,
                                g.module_watchdog_register, g.safe_l_register, g.safe_r_register}) +
                      1;
  const int input = std::max(g.angle_register + n, g.sequence_register + 1);
  holding_.assign(static_cast<std::size_t>(holding), 0);
  input_.assign(static_cast<std::size_t>(input), 0);
  x_.x1 = o_.x1_start;
  x_.x2 = 0.0;
  if (g.module_watchdog_register >= 0)  // the factory setting, in the register's counts
    holding_[static_cast<std::size_t>(g.module_watchdog_register)] =
        static_cast<std::uint16_t>(std::clamp(std::lround(o_.watchdog / g.module_watchdog_unit), 0L, 65535L));
  // At power-up the outputs are at the safe values (the factory's 0 counts where a register holds them).
  holding_[static_cast<std::size_t>(g.valve_l_register)] = safe_counts(g.safe_l_register);
  holding_[static_cast<std::size_t>(g.valve_r_register)] = safe_counts(g.safe_r_register);
  cmd_l_ = p_l_ = counts_to_volts(holding_[static_cast<std::size_t>(g.valve_l_register)], g);
  cmd_r_ = p_r_ = counts_to_volts(holding_[static_cast<std::size_t>(g.valve_r_register)], g);
  sample_sensor(0);
}

std::uint16_t EmulatorCore::safe_counts(int reg) const noexcept {
  if (reg >= 0) return holding_[static_cast<std::size_t>(reg)];
  const double v = s_.gateway.safe_output == "vent" ? 0.0 : s_.plant.pam.u_o;  // set with the module's own tool
  return volts_to_counts(v, s_.gateway);
}

double EmulatorCore::watchdog_time() const noexcept {
  const auto& g = s_.gateway;
  if (g.module_watchdog_register < 0) return o_.watchdog;
  return holding_[static_cast<std::size_t>(g.module_watchdog_register)] * g.module_watchdog_unit;
}

bool EmulatorCore::safety_register(int a) const noexcept {
  const auto& g = s_.gateway;
  return a >= 0 && (a == g.module_watchdog_register || a == g.safe_l_register || a == g.safe_r_register);
}

void EmulatorCore::sample_sensor(std::uint64_t k) {
  if (fault_ == EmuFault::Stale) return;  // nothing updates, the counter neither
  ++sequence_;
  const auto& g = s_.gateway;
  if (g.sequence_register >= 0) input_[static_cast<std::size_t>(g.sequence_register)] = sequence_;
  if (fault_ == EmuFault::Stuck) return;
  double angle = x_.x1 + o_.noise * (2.0 * math::uniform01(s_.seed, 0, kSensorStream, k) - 1.0);
  if (fault_ == EmuFault::Jump) angle += fault_arg_ > 0.0 ? fault_arg_ * 1e-3 : 0.5;
  if (fault_ == EmuFault::OutOfRange) angle = g.angle_max + 0.5;
  if (fault_ == EmuFault::Nan) angle = std::nan("");
  encode_angle(angle, g, &input_[static_cast<std::size_t>(g.angle_register)]);
}

void EmulatorCore::advance(double now) {
  const auto& p = s_.plant;
  const double h = o_.step;
  while (t_ + h <= now + 1e-12) {
    // The valves: a first-order lag (exact discretisation) towards the setpoints.
    if (o_.valve_lag > 0.0) {
      const double a = std::exp(-h / o_.valve_lag);
      p_l_ = cmd_l_ + (p_l_ - cmd_l_) * a;
      p_r_ = cmd_r_ + (p_r_ - cmd_r_) * a;
    } else {
      p_l_ = cmd_l_;
      p_r_ = cmd_r_;
    }
    // The disturbance's rand1 is drawn anew every control period, as in pam-sim.
    const auto period_index =
        static_cast<std::uint64_t>((t_ + 0.5 * h) / s_.period);  // mid-step: no rounding at the boundary
    const double r1 = math::uniform01(s_.seed, 0, math::RandomStream::Disturbance, period_index);
    auto f = [&](const math::PlantState& s) { return math::pam_derivative(p.pam, p.disturbance, s, p_l_, p_r_, r1); };
    const math::PlantState k1 = f(x_);
    const math::PlantState k2 = f({x_.x1 + 0.5 * h * k1.x1, x_.x2 + 0.5 * h * k1.x2});
    const math::PlantState k3 = f({x_.x1 + 0.5 * h * k2.x1, x_.x2 + 0.5 * h * k2.x2});
    const math::PlantState k4 = f({x_.x1 + h * k3.x1, x_.x2 + h * k3.x2});
    x_.x1 += h / 6.0 * (k1.x1 + 2 * k2.x1 + 2 * k3.x1 + k4.x1);
    x_.x2 += h / 6.0 * (k1.x2 + 2 * k2.x2 + 2 * k3.x2 + k4.x2);
    if (std::abs(x_.x1) > o_.end_stop || !std::isfinite(x_.x1) || !std::isfinite(x_.x2)) {
      x_.x1 = std::isfinite(x_.x1) ? std::copysign(o_.end_stop, x_.x1) : 0.0;  // the mechanical stop
      x_.x2 = 0.0;
    }
    ++steps_;
    t_ = static_cast<double>(steps_) * h;
    const auto k = static_cast<std::uint64_t>(t_ / o_.sensor_period + 1e-9);
    if (k != sensor_k_) {
      sensor_k_ = k;
      sample_sensor(k);
    }
  }
  const double wd = watchdog_time();
  if (!safe_ && wd > 0.0 && now - last_write_ > wd) {
    const auto& g = s_.gateway;
    holding_[static_cast<std::size_t>(g.valve_l_register)] = safe_counts(g.safe_l_register);
    holding_[static_cast<std::size_t>(g.valve_r_register)] = safe_counts(g.safe_r_register);
    cmd_l_ = counts_to_volts(holding_[static_cast<std::size_t>(g.valve_l_register)], g);
    cmd_r_ = counts_to_volts(holding_[static_cast<std::size_t>(g.valve_r_register)], g);
    safe_ = true;
    ++trips_;
    apply_outputs(now, true);
    events_.push_back("watchdog: no write for " + std::to_string(now - last_write_) + " s -> outputs safe (" +
                      std::to_string(cmd_l_) + " V, " + std::to_string(cmd_r_) + " V)");
  }
}

void EmulatorCore::apply_outputs(double now, bool by_watchdog) {
  const auto& g = s_.gateway;
  ValveRecord r;
  r.t = o_.wall_offset + now;
  r.left = holding_[static_cast<std::size_t>(g.valve_l_register)];
  r.right = holding_[static_cast<std::size_t>(g.valve_r_register)];
  r.u_l = counts_to_volts(r.left, g);
  r.u_r = counts_to_volts(r.right, g);
  const double tol = 0.5 / g.valve_counts_per_volt;  // half a count
  auto inside = [&](double v) { return v >= s_.plant.valves.v_min - tol && v <= s_.plant.valves.v_max + tol; };
  r.in_range = inside(r.u_l) && inside(r.u_r);
  r.by_watchdog = by_watchdog;
  if (!r.in_range) ++out_of_range_;
  if (!by_watchdog) {
    cmd_l_ = r.u_l;
    cmd_r_ = r.u_r;
  }
  record_.push_back(r);
}

bool EmulatorCore::write_holding(int addr, const std::uint16_t* v, int n, double now) {
  if (addr < 0 || n <= 0 || addr + n > holding_count()) return false;
  if (o_.refuse_watchdog)
    for (int i = 0; i < n; ++i)
      if (safety_register(addr + i)) return false;  // a module that has no such register
  advance(now);
  const auto& g = s_.gateway;
  bool valves = false, control = false;
  for (int i = 0; i < n; ++i) {
    const int a = addr + i;
    if (safety_register(a) && holding_[static_cast<std::size_t>(a)] != v[i])
      events_.push_back("register " + std::to_string(a) + " set to " + std::to_string(v[i]) +
                        (a == g.module_watchdog_register
                             ? " (watchdog " + std::to_string(v[i] * g.module_watchdog_unit) + " s)"
                             : " (a safe value)"));
    holding_[static_cast<std::size_t>(a)] = v[i];
    valves = valves || a == g.valve_l_register || a == g.valve_r_register;
    control = control || a == o_.control_register || a == o_.control_register + 1;
  }
  if (valves) {
    last_write_ = now;
    safe_ = false;
    apply_outputs(now, false);
  }
  if (control) {
    const int code = holding_[static_cast<std::size_t>(o_.control_register)];
    if (code > 8) {
      holding_[static_cast<std::size_t>(o_.control_register)] = 0;
      return false;
    }
    set_fault(static_cast<EmuFault>(code), holding_[static_cast<std::size_t>(o_.control_register + 1)], now);
  }
  return true;
}

bool EmulatorCore::read_holding(int addr, std::uint16_t* out, int n) const {
  if (addr < 0 || n <= 0 || addr + n > holding_count()) return false;
  std::copy_n(holding_.begin() + addr, n, out);
  return true;
}

bool EmulatorCore::read_input(int addr, std::uint16_t* out, int n) const {
  if (addr < 0 || n <= 0 || addr + n > input_count()) return false;
  std::copy_n(input_.begin() + addr, n, out);
  return true;
}

void EmulatorCore::set_fault(EmuFault f, double arg, double now) {
  if (f == fault_ && arg == fault_arg_) return;
  fault_ = f;
  fault_arg_ = arg;
  holding_[static_cast<std::size_t>(o_.control_register)] = static_cast<std::uint16_t>(f);
  holding_[static_cast<std::size_t>(o_.control_register + 1)] =
      static_cast<std::uint16_t>(std::clamp(arg, 0.0, 65535.0));
  events_.push_back(std::string("fault: ") + emu_fault_name(f) + " (argument " + std::to_string(arg) +
                    ") at t = " + std::to_string(now) + " s");
  sample_sensor(sensor_k_);  // the input image shows it at once
}

std::vector<ValveRecord> EmulatorCore::take_record() {
  std::vector<ValveRecord> r;
  r.swap(record_);
  return r;
}

std::vector<std::string> EmulatorCore::take_events() {
  std::vector<std::string> r;
  r.swap(events_);
  return r;
}

}  // namespace pam::rig
