// A classic PD-type ILC with current-iteration feedback (the baseline most users know):
//   u_k(t)   = u_ff,k(t) - kp_fb e1_k(t) - kd_fb e2_k(t)
//   u_ff,k(t) = Q[ u_{k-1}(t) - kp e1_{k-1}(t) - kd e2_{k-1}(t) ]
// i.e. the u_k = u_{k-1} + kp e1_{k-1} + kd e2_{k-1} written with the paper's error sign
// e = x - x_d, so positive gains learn. The feedback part is there because the plant of
// Section V is open-loop unstable (u_o h1 > 0). Q is an optional zero-phase first-order
// low-pass (forward-backward) applied to the learned feed-forward between iterations.
// Profile per sample: [u_ff of the next iteration].
#pragma once

#include "math/control_law.hpp"
#include "math/law_params.hpp"

namespace pam::math {

class PdIlcLaw final : public ControlLaw {
 public:
  explicit PdIlcLaw(PdIlcParams params);

  const char* name() const noexcept override { return "pd-ilc"; }
  int profile_width() const noexcept override { return 1; }
  ProfileLayout layout() const override { return pd_ilc_layout(); }
  void begin_iteration() noexcept override { have_s0_ = false; }
  StepOutput step(const StepInput& in, const double* prev, double* next) noexcept override;
  void end_iteration(double* profile, std::size_t samples) noexcept override;

 private:
  PdIlcParams p_;
  bool have_s0_ = false;
  double abs_s0_ = 0.0;
};

// Zero-phase first-order low-pass, in place, on n values spaced by stride: one forward and one
// backward pass of y = a y + (1 - a) x with a = exp(-2 pi fc Ts), each started at its first value.
void zero_phase_lowpass(double* data, std::size_t n, std::size_t stride, double cutoff_hz, double period) noexcept;

}  // namespace pam::math
