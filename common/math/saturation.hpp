// Saturation functions of Section III: sat_{a,b}(x) for scalars, and the
// paper's sat_{-1,1}(s/phi) with the phi = 0 limit handled. Pure, header-only, no Eigen
// (the vector form: saturation_vector.hpp).
#pragma once

namespace pam::math {

// sat_{lo,hi}(x): x clamped to [lo, hi]. Requires lo <= hi.
inline double sat(double x, double lo, double hi) noexcept { return x > hi ? hi : (x < lo ? lo : x); }

inline double sign(double x) noexcept { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

// sat_{-1,1}(s / width) for a boundary-layer width >= 0. At width = 0 the layer has
// vanished and the limit is sign(s) (0 for s = 0), so no division by zero happens.
inline double sat_ratio(double s, double width) noexcept {
  if (width <= 0.0) return sign(s);
  return sat(s / width, -1.0, 1.0);
}

}  // namespace pam::math
