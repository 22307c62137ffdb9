// The plant harness's backend: the simulation (SimBackend, or SimLagBackend for plant.backend
// sim_lag) behind a wrapper that can also play a rig (homing that takes a few calls or fails, a
// latched rig fault after some periods, a start state that is not valid) and checks what the
// plant core asks of it: every voltage applied is finite and within the valves' range, and
// nothing is applied after the safe output until the next iteration starts.
#pragma once

#include <cmath>
#include <memory>
#include <string>

#include "fuzz/fuzz_support.hpp"
#include "services/plant/plant_backend.hpp"

namespace pam::fuzz {

class CheckedBackend final : public services::PlantBackend {
 public:
  CheckedBackend(std::unique_ptr<services::PlantBackend> inner, const math::ValveLimits& limits)
      : inner_(std::move(inner)), limits_(limits) {}

  // --- what the script sets
  int homing_calls = 0;           // home() answers Moving this many times after each reset
  bool homing_fails = false;      // ... then Failed
  std::uint64_t fault_after = 0;  // a rig fault after this many applies (0: never)
  bool bad_start = false;         // state_ok() false until the next apply
  bool on_arrival = false;        // outputs_on_arrival(): the gateway's way

  // --- what the harness reads
  std::uint64_t applies = 0;
  bool safe = false;  // the safe output is on (since the last reset)

  const char* name() const noexcept override { return "checked"; }
  void reset(std::uint64_t seed, std::uint32_t iteration) override {
    inner_->reset(seed, iteration);
    homing_left_ = homing_calls;
    safe = false;
  }
  services::HomeResult home(double now) override {
    if (homing_left_ > 0) {
      --homing_left_;
      return services::HomeResult::Moving;
    }
    return homing_fails ? services::HomeResult::Failed : inner_->home(now);
  }
  void begin_run(double now) override { inner_->begin_run(now); }
  void idle(double now) noexcept override { inner_->idle(now); }
  const std::string* rig_fault() const noexcept override { return fault_.empty() ? nullptr : &fault_; }
  void clear_fault(double) override { fault_.clear(); }
  bool outputs_on_arrival() const noexcept override { return on_arrival; }
  void output(double u_l, double u_r) noexcept override { check_voltages(u_l, u_r); }
  math::PlantState state() const noexcept override { return inner_->state(); }
  void apply(double u_l, double u_r, double period, std::uint64_t sample) noexcept override {
    PAM_FUZZ_CHECK(!safe);  // nothing moves the valves after the safe output
    check_voltages(u_l, u_r);
    PAM_FUZZ_CHECK(std::isfinite(period) && period > 0);
    ++applies;
    bad_start = false;
    inner_->apply(u_l, u_r, period, sample);
    if (fault_after > 0 && applies == fault_after) fault_ = "sensor stuck (a fuzz script)";
  }
  bool safe_output() noexcept override {
    safe = true;
    return inner_->safe_output();
  }
  bool state_ok() const noexcept override { return !bad_start && inner_->state_ok(); }

 private:
  void check_voltages(double u_l, double u_r) const {
    PAM_FUZZ_CHECK(std::isfinite(u_l) && std::isfinite(u_r));
    PAM_FUZZ_CHECK(u_l >= limits_.v_min && u_l <= limits_.v_max && u_r >= limits_.v_min && u_r <= limits_.v_max);
  }
  std::unique_ptr<services::PlantBackend> inner_;
  math::ValveLimits limits_;
  int homing_left_ = 0;
  std::string fault_;
};

}  // namespace pam::fuzz
