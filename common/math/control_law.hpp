// The interface every control law implements: a per-sample step of iteration k that reads the
// stored profile of iteration k-1 at this sample and writes the profile of iteration k.
#pragma once

#include <cmath>
#include <cstddef>

#include "math/filtering_error.hpp"
#include "math/profile_layout.hpp"

namespace pam::math {

struct StepInput {
  double t = 0.0;   // time since the start of the iteration [s]
  double x1 = 0.0;  // measured angle [rad]
  double x2 = 0.0;  // measured angular velocity [rad/s]
  ReferenceSample ref;
};

struct StepOutput {
  double e1 = 0.0;
  double e2 = 0.0;
  double s = 0.0;
  // The error the law constrains: s_phi (12) for blf and unconstrained, s_eta for fixed-layer;
  // pd-ilc reports s_phi with the configured lambda and mu as a diagnostic.
  double s_layer = 0.0;
  double width = 0.0;  // boundary layer width: phi_k(t) (13), or eta for fixed-layer
  double u1 = 0.0;
  double u2 = 0.0;
  double u = 0.0;
  // The input was not finite (a NaN from a sensor, say): u = 0 and the profile of iteration
  // k-1 was carried over unchanged at this sample.
  bool fault = false;
};

// Every law's one guard against a non-finite input (a NaN from a sensor, a broken reference): true
// when the step must end here, with `next` = `prev` at this sample (width doubles: one bad sample
// cannot poison the stored profile) and `out` = nothing commanded (u = 0), fault set.
inline bool non_finite_input(const StepInput& in, const double* prev, double* next, int width,
                             StepOutput& out) noexcept {
  if (std::isfinite(in.t) && std::isfinite(in.x1) && std::isfinite(in.x2) && std::isfinite(in.ref.x1d) &&
      std::isfinite(in.ref.x2d) && std::isfinite(in.ref.x1dd))
    return false;
  for (int i = 0; i < width; ++i) next[i] = prev[i];
  out = StepOutput{};
  out.fault = true;
  return true;
}

class ControlLaw {
 public:
  virtual ~ControlLaw() = default;

  virtual const char* name() const noexcept = 0;
  // Number of doubles stored per sample in an iteration profile.
  virtual int profile_width() const noexcept = 0;
  // The name of each of those doubles (profile_layout.hpp): export, telemetry, dashboards.
  virtual ProfileLayout layout() const = 0;
  // Resets the per-iteration state (s_k(0) is taken from the first step after this call).
  virtual void begin_iteration() noexcept = 0;
  // One sample. prev: profile_width() doubles of iteration k-1 at this sample (all zero for the
  // first iteration: w_{-1} = 0 etc.); next: receives iteration k's profile at this sample.
  // Real-time safe: does not allocate, lock, log or throw.
  virtual StepOutput step(const StepInput& in, const double* prev, double* next) noexcept = 0;
  // Called once after the last sample of an iteration, on the whole profile of iteration k
  // (samples x profile_width(), sample-major), before it is stored. Default: nothing.
  virtual void end_iteration(double* /*profile*/, std::size_t /*samples*/) noexcept {}
};

}  // namespace pam::math
