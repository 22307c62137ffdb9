// What the plant service drives: the simulated PAM joint or (a later issue) a hardware gateway.
// The plant service and the controller cannot tell which one is behind this interface.
#pragma once

#include <cstdint>
#include <memory>

#include "config/experiment.hpp"
#include "math/pam_plant.hpp"

namespace pam::services {

class PlantBackend {
 public:
  virtual ~PlantBackend() = default;
  virtual const char* name() const noexcept = 0;
  // Bring the joint to the start region of iteration `iteration` (the simulation: the initial
  // state drawn from (seed, iteration)).
  virtual void reset(std::uint64_t seed, std::uint32_t iteration) = 0;
  virtual math::PlantState state() const noexcept = 0;
  // Apply the valve voltages for one period (zero-order hold).
  virtual void apply(double u_l, double u_r, double period, std::uint64_t sample) noexcept = 0;
  // Both valves to the preload voltage: u = 0 in (1).
  virtual void safe_output() noexcept = 0;
  // False when the measurement is not valid (not finite, or beyond the configured limits).
  virtual bool state_ok() const noexcept = 0;
};

class SimBackend final : public PlantBackend {
 public:
  explicit SimBackend(const math::PlantParams& p) : plant_(p) {}
  const char* name() const noexcept override { return "sim"; }
  void reset(std::uint64_t seed, std::uint32_t iteration) override { plant_.reset(seed, iteration); }
  math::PlantState state() const noexcept override { return plant_.state(); }
  void apply(double u_l, double u_r, double period, std::uint64_t sample) noexcept override {
    plant_.step(u_l, u_r, period, sample);
  }
  void safe_output() noexcept override {}  // the simulation simply stops integrating
  bool state_ok() const noexcept override { return plant_.state_ok(); }

 private:
  math::PamPlant plant_;
};

std::unique_ptr<PlantBackend> make_backend(const config::Experiment& e);

}  // namespace pam::services
