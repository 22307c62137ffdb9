#include "math/pd_ilc_law.hpp"

#include <cmath>
#include <stdexcept>

namespace pam::math {

PdIlcLaw::PdIlcLaw(PdIlcParams params) : p_(params) {
  if (!(p_.period > 0.0)) throw std::invalid_argument("pd-ilc period must be > 0");
}

StepOutput PdIlcLaw::step(const StepInput& in, const double* prev, double* next) noexcept {
  StepOutput out;
  if (non_finite_input(in, prev, next, profile_width(), out)) return out;
  const TrackingError e = tracking_error(in.x1, in.x2, in.ref, p_.lambda);
  if (!have_s0_) {
    abs_s0_ = std::abs(e.s);
    have_s0_ = true;
  }
  out.e1 = e.e1;
  out.e2 = e.e2;
  out.s = e.s;
  out.width = boundary_width(abs_s0_, p_.mu, in.t);
  out.s_layer = layer_error(e.s, out.width);
  out.u1 = prev[0];                             // learned feed-forward
  out.u2 = -p_.kp_fb * e.e1 - p_.kd_fb * e.e2;  // current-iteration feedback
  out.u = out.u1 + out.u2;
  next[0] = out.u - p_.kp * e.e1 - p_.kd * e.e2;  // feed-forward of iteration k+1 (before Q)
  return out;
}

void PdIlcLaw::end_iteration(double* profile, std::size_t samples) noexcept {
  if (p_.q_cutoff_hz > 0.0) zero_phase_lowpass(profile, samples, 1, p_.q_cutoff_hz, p_.period);
}

void zero_phase_lowpass(double* data, std::size_t n, std::size_t stride, double cutoff_hz, double period) noexcept {
  if (n == 0) return;
  const double a = std::exp(-2.0 * M_PI * cutoff_hz * period);
  double y = data[0];
  for (std::size_t i = 0; i < n; ++i) {
    y = a * y + (1.0 - a) * data[i * stride];
    data[i * stride] = y;
  }
  y = data[(n - 1) * stride];
  for (std::size_t i = n; i-- > 0;) {
    y = a * y + (1.0 - a) * data[i * stride];
    data[i * stride] = y;
  }
}

}  // namespace pam::math
