// Fuzzy logic system (7)-(9): Gaussian membership functions on a grid of fuzzy sets,
// singleton fuzzification, product inference and centre-average defuzzification.
// The rules are every combination of one set per input (N = prod_i N_i rules), ordered with
// the last input varying fastest: rule l = j_1 * N_2 + j_2 for two inputs.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "math/fuzzy_sets.hpp"

namespace pam::math {

class FuzzyBasis {
 public:
  // Allocates the work buffers. Throws std::invalid_argument on an empty set list or width <= 0.
  explicit FuzzyBasis(std::vector<FuzzyInputSets> inputs);

  int input_count() const noexcept { return static_cast<int>(inputs_.size()); }
  int rule_count() const noexcept { return rules_; }

  // (8): z_l(chi) = prod_i mu_i(chi_i) / sum_l prod_i mu_i(chi_i). Because the rules form a
  // full grid, the denominator factorises into prod_i sum_j mu_ij(chi_i), so z is the outer
  // product of per-input normalised memberships. chi.size() == input_count(), z.size() ==
  // rule_count(). No allocation, no throw.
  void evaluate(const double* chi, Eigen::Ref<Eigen::VectorXd> z) const noexcept;

  // (9): y = p^T z(chi).
  double output(const double* chi, const Eigen::Ref<const Eigen::VectorXd>& p,
                Eigen::Ref<Eigen::VectorXd> z_work) const noexcept;

 private:
  std::vector<FuzzyInputSets> inputs_;
  int rules_ = 0;
  mutable std::vector<double> normalised_;  // per-input normalised memberships, concatenated
};

}  // namespace pam::math
