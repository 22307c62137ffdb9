// The fuzzy sets of the approximator (7)-(9), as a law's parameters name them: plain values, no
// Eigen (math/fuzzy_system.hpp computes with them), so that the law's parameters
// (math/law_params.hpp) and the configuration that fills them need no linear algebra.
#pragma once

#include <vector>

namespace pam::math {

// Fuzzy sets of one input: Gaussian mu_j(x) = exp(-0.5 ((x - c_j) / width)^2).
struct FuzzyInputSets {
  std::vector<double> centres;
  double width = 0.7;
};

// Section V: 7 sets per input, centres -1.5..1.5 step 0.5, width 0.7.
FuzzyInputSets section5_fuzzy_sets();

}  // namespace pam::math
