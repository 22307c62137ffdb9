// plant.backend: sim. The PAM joint of Section V simulated in pam-plant: the model (6) with Table 1
// (math::PamPlant), bit for bit what pam-sim integrates.
#pragma once

#include "services/plant/plant_backend.hpp"

namespace pam::services {

class SimBackend final : public PlantBackend {
 public:
  explicit SimBackend(const math::PlantParams& p) : plant_(p) {}
  explicit SimBackend(const config::Experiment& e) : SimBackend(e.plant) {}
  const char* name() const noexcept override { return "sim"; }
  void reset(std::uint64_t seed, std::uint32_t iteration) override { plant_.reset(seed, iteration); }
  math::PlantState state() const noexcept override { return plant_.state(); }
  void apply(double u_l, double u_r, double period, std::uint64_t sample) noexcept override {
    plant_.step(u_l, u_r, period, sample);
  }
  bool safe_output() noexcept override { return true; }  // the simulation simply stops integrating
  bool state_ok() const noexcept override { return plant_.state_ok(); }

 private:
  math::PamPlant plant_;
};

}  // namespace pam::services
