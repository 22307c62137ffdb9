#include "math/fuzzy_system.hpp"

#include <cmath>
#include <stdexcept>

namespace pam::math {

FuzzyInputSets section5_fuzzy_sets() {
  FuzzyInputSets sets;
  for (int j = 0; j < 7; ++j) sets.centres.push_back(-1.5 + 0.5 * j);
  sets.width = 0.7;
  return sets;
}

FuzzyBasis::FuzzyBasis(std::vector<FuzzyInputSets> inputs) : inputs_(std::move(inputs)) {
  if (inputs_.empty()) throw std::invalid_argument("fuzzy system needs at least one input");
  rules_ = 1;
  std::size_t total = 0;
  for (const auto& in : inputs_) {
    if (in.centres.empty()) throw std::invalid_argument("fuzzy input has no sets");
    if (!(in.width > 0.0)) throw std::invalid_argument("fuzzy set width must be > 0");
    rules_ *= static_cast<int>(in.centres.size());
    total += in.centres.size();
  }
  normalised_.assign(total, 0.0);
}

void FuzzyBasis::evaluate(const double* chi, Eigen::Ref<Eigen::VectorXd> z) const noexcept {
  // Per input: Gaussian memberships (Section V), normalised by their sum.
  std::size_t offset = 0;
  for (std::size_t i = 0; i < inputs_.size(); ++i) {
    const auto& in = inputs_[i];
    double sum = 0.0;
    for (std::size_t j = 0; j < in.centres.size(); ++j) {
      const double d = (chi[i] - in.centres[j]) / in.width;
      const double mu = std::exp(-0.5 * d * d);
      normalised_[offset + j] = mu;
      sum += mu;
    }
    // Far outside every set all memberships underflow to 0; the limit of (8) is then the
    // nearest edge set alone.
    if (sum > 0.0) {
      for (std::size_t j = 0; j < in.centres.size(); ++j) normalised_[offset + j] /= sum;
    } else {
      const bool below = chi[i] < in.centres.front();
      normalised_[offset + (below ? 0 : in.centres.size() - 1)] = 1.0;
    }
    offset += in.centres.size();
  }
  // Outer product over the inputs, last input fastest, expanded in place from the back.
  int size = 1;
  z[0] = 1.0;
  offset = 0;
  for (const auto& in : inputs_) {
    const int n = static_cast<int>(in.centres.size());
    for (int a = size - 1; a >= 0; --a) {
      const double za = z[a];
      for (int j = n - 1; j >= 0; --j) z[a * n + j] = za * normalised_[offset + static_cast<std::size_t>(j)];
    }
    size *= n;
    offset += in.centres.size();
  }
}

double FuzzyBasis::output(const double* chi, const Eigen::Ref<const Eigen::VectorXd>& p,
                          Eigen::Ref<Eigen::VectorXd> z_work) const noexcept {
  evaluate(chi, z_work);
  return p.dot(z_work);
}

}  // namespace pam::math
