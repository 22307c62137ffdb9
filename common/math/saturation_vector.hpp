// sat_{lo,hi} of Section III on an Eigen vector, element-wise (the scalar forms: saturation.hpp).
#pragma once

#include <Eigen/Core>

#include "math/saturation.hpp"

namespace pam::math {

// Element-wise sat_{lo,hi} of a vector, written into out (same size; no allocation).
inline void sat(const Eigen::Ref<const Eigen::VectorXd>& x, double lo, double hi,
                Eigen::Ref<Eigen::VectorXd> out) noexcept {
  out = x.cwiseMax(lo).cwiseMin(hi);
}

}  // namespace pam::math
