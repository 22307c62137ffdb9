// plant.backend: sim_lag. The simulation of plant.backend sim with valves that are not instant: each
// valve voltage reaches its muscle through a first-order lag v' = (u - v) / tau, tau = plant.valve_lag
// (a proportional valve filling the muscle). With u held over a period T (zero-order hold),
//   v(t) = u + (v0 - u) e^{-t/tau},
// so a period ends at v(T) = u + (v0 - u) e^{-T/tau}, and the muscle is driven over it by the mean of
// v, u + (v0 - u) (tau/T) (1 - e^{-T/tau}). The valves rest at the preload u_o when an iteration
// starts. tau = 0 is plant.backend sim exactly.
#pragma once

#include <cmath>

#include "services/plant/plant_backend.hpp"

namespace pam::services {

class SimLagBackend final : public PlantBackend {
 public:
  explicit SimLagBackend(const config::Experiment& e)
      : plant_(e.plant), tau_(e.plant_service.valve_lag), u_o_(e.plant.pam.u_o), v_l_(u_o_), v_r_(u_o_) {}
  const char* name() const noexcept override { return "sim_lag"; }
  void reset(std::uint64_t seed, std::uint32_t iteration) override {
    plant_.reset(seed, iteration);
    v_l_ = v_r_ = u_o_;
  }
  math::PlantState state() const noexcept override { return plant_.state(); }
  void apply(double u_l, double u_r, double period, std::uint64_t sample) noexcept override {
    const double end = tau_ > 0.0 ? std::exp(-period / tau_) : 0.0;      // e^{-T/tau}
    const double mean = tau_ > 0.0 ? tau_ / period * (1.0 - end) : 0.0;  // (tau/T)(1 - e^{-T/tau})
    plant_.step(u_l + (v_l_ - u_l) * mean, u_r + (v_r_ - u_r) * mean, period, sample);
    v_l_ = u_l + (v_l_ - u_l) * end;
    v_r_ = u_r + (v_r_ - u_r) * end;
  }
  bool safe_output() noexcept override { return true; }  // the simulation simply stops integrating
  bool state_ok() const noexcept override { return plant_.state_ok(); }
  // The voltages at the muscles at the end of the last period [V].
  double valve_l() const noexcept { return v_l_; }
  double valve_r() const noexcept { return v_r_; }

 private:
  math::PamPlant plant_;
  double tau_;  // [s]
  double u_o_;
  double v_l_, v_r_;
};

}  // namespace pam::services
