// Tracking errors, the filtering error s = lambda e1 + e2, the boundary layers (12)-(13) and
// the fixed layer of Comparison B, and the barrier terms of (15)-(16). Pure, header-only.
#pragma once

#include <cmath>

#include "math/saturation.hpp"

namespace pam::math {

// One sample of the desired trajectory: x1d, x2d = dx1d/dt, x1dd = d^2 x1d/dt^2.
struct ReferenceSample {
  double x1d = 0.0;
  double x2d = 0.0;
  double x1dd = 0.0;
};

struct TrackingError {
  double e1 = 0.0;  // x1 - x1d
  double e2 = 0.0;  // x2 - x2d (ERRATA: the paper prints x_{1,k} - x_{2,d})
  double s = 0.0;   // lambda e1 + e2 (Sec. III)
};

inline TrackingError tracking_error(double x1, double x2, const ReferenceSample& r, double lambda) noexcept {
  TrackingError e;
  e.e1 = x1 - r.x1d;
  e.e2 = x2 - r.x2d;
  e.s = lambda * e.e1 + e.e2;
  return e;
}

// (13): phi_k(t) = |s_k(0)| e^{-mu t}.
inline double boundary_width(double abs_s0, double mu, double t) noexcept { return abs_s0 * std::exp(-mu * t); }

// (12): s_phi = s - phi sat_{-1,1}(s / phi). Zero inside the layer, |s| - phi outside, so
// s_phi(0) = 0 for every iteration. With phi = eta constant this is s_eta of Comparison B.
inline double layer_error(double s, double width) noexcept { return s - width * sat_ratio(s, width); }

// Terms of the barrier Lyapunov function (15): varpi1 = b^2 + s_phi^2, varpi2 = b^2 - s_phi^2,
// V = s_phi^2 / (2 varpi2^2).
struct BarrierTerms {
  double varpi1 = 0.0;
  double varpi2 = 0.0;
  double V = 0.0;
};

inline BarrierTerms barrier_terms(double s_phi, double b_s) noexcept {
  BarrierTerms b;
  const double b2 = b_s * b_s;
  const double s2 = s_phi * s_phi;
  b.varpi1 = b2 + s2;
  b.varpi2 = b2 - s2;
  b.V = s2 / (2.0 * b.varpi2 * b.varpi2);
  return b;
}

}  // namespace pam::math
