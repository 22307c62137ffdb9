// The adaptive learning fuzzy ILC laws of the paper, sharing one implementation:
//   Barrier       - the proposed law (22)-(28) with the barrier factor varpi1/varpi2^3;
//   Unconstrained - Comparison A (59)-(65): the same law without the barrier;
//   FixedLayer    - Comparison B (66)-(72): a time-invariant boundary layer eta.
// Profile per sample (the difference-learned parameters): [w (4), theta (N rules), rho, varrho].
#pragma once

#include <Eigen/Core>
#include <vector>

#include "math/control_law.hpp"
#include "math/fuzzy_system.hpp"
#include "math/law_params.hpp"

namespace pam::math {

enum class AdaptiveVariant { Barrier, Unconstrained, FixedLayer };

class AdaptiveIlcLaw final : public ControlLaw {
 public:
  AdaptiveIlcLaw(AdaptiveVariant variant, AdaptiveLawParams params);

  const char* name() const noexcept override;
  int profile_width() const noexcept override { return 4 + rules_ + 2; }
  ProfileLayout layout() const override { return adaptive_layout(rules_); }
  void begin_iteration() noexcept override { have_s0_ = false; }
  StepOutput step(const StepInput& in, const double* prev, double* next) noexcept override;
  // The robust variant's work between iterations: leakage, then the Q filter (nothing when off).
  void end_iteration(double* profile, std::size_t samples) noexcept override;

  int rule_count() const noexcept { return rules_; }
  const AdaptiveLawParams& params() const noexcept { return p_; }
  // The factor the learning laws used at the last step (after the safeguard), for tests.
  double last_learning_factor() const noexcept { return last_factor_; }
  // The per-sample loop gain of the learning at the last step, G = Ts g1 F (gamma2 |xi|^2 +
  // gamma3 |varphi|^2), for an input gain g1: the iteration-domain analysis of
  // ROBUST_LEARNING.md uses it. Not on the hot path (computed here, from the last step's terms).
  double last_loop_gain(double g1) const noexcept {
    return p_.period * g1 * last_factor_ * (p_.gamma2 * xi_.squaredNorm() + p_.gamma3 * phi_.squaredNorm());
  }

 private:
  AdaptiveVariant variant_;
  AdaptiveLawParams p_;
  FuzzyBasis basis_;
  int rules_;
  bool have_s0_ = false;
  double abs_s0_ = 0.0;
  double last_factor_ = 0.0;
  Eigen::VectorXd phi_;                           // fuzzy basis at the current state (work buffer, sized once)
  Eigen::Vector4d xi_ = Eigen::Vector4d::Zero();  // xi of (18) at the current step (work buffer)
};

}  // namespace pam::math
