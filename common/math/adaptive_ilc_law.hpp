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

namespace pam::math {

enum class AdaptiveVariant { Barrier, Unconstrained, FixedLayer };

// Discrete-time safeguard of the barrier law (off reproduces the paper as printed).
//   Cap:       the barrier factor F = varpi1/varpi2^3 is reduced so that the per-sample loop gain
//              G = Ts g1_max F (gamma2 |xi|^2 + gamma3 |phi|^2 + gamma5) never exceeds kappa.
//   Normalize: F is divided by (1 + G / kappa), a smooth version of the cap (as in normalised LMS).
// With a safeguard on, a sample outside the barrier (|s_phi| >= b_s) uses the capped factor
// with its sign kept positive instead of the sign-flipped factor of the printed law.
enum class SafeguardMode { Off, Cap, Normalize };

// The robust variant (law.robust.*, issue 9; common/math/ROBUST_LEARNING.md says why each piece is
// there and what it does to the figures). Every field at its default leaves the law as printed.
//   q_cutoff_hz   zero-phase low-pass Q of every learned column along time, between iterations
//                 (the robustness filter of classic ILC): the per-sample learning has an iteration-
//                 domain gain above 1 at high frequencies in discrete time, and Q removes them.
//   leakage       sigma-modification in the iteration domain: profile <- (1 - sigma) profile
//                 between iterations (towards the prior 0), so nothing can drift without bound.
//   dead_zone     the learning laws (25)-(28) see s_phi - delta sat(s_phi / delta): no learning
//                 from errors at the noise level (the feedback still sees s_phi).
//   learn_after   no learning for t < learn_after [s]: the first samples' errors are set by the
//                 initial state and by inputs that came before them, which no learning can change.
//   projection    w_k, theta_k, rho_k, varrho_k kept inside their bounds after the update (the
//                 printed laws saturate the previous iteration's value only).
struct RobustParams {
  double q_cutoff_hz = 0.0;
  double leakage = 0.0;
  double dead_zone = 0.0;
  double learn_after = 0.0;
  bool projection = false;
  bool any() const noexcept {
    return q_cutoff_hz > 0.0 || leakage > 0.0 || dead_zone > 0.0 || learn_after > 0.0 || projection;
  }
};

struct AdaptiveLawParams {
  double lambda = 2.0;                       // filtering error gain (Sec. III)
  double mu = 5.0;                           // boundary layer decay rate (13) [1/s]
  double gamma1 = 5.0;                       // feedback gain (23)
  double gamma2 = 1.0;                       // learning gain of w (25)
  double gamma3 = 1.0;                       // learning gain of theta (26)
  double gamma4 = 0.01;                      // learning gain of rho (27)
  double gamma5 = 0.01;                      // learning gain of varrho (28)
  double b_s = 0.25;                         // barrier on |s_phi| (15)
  double eta = 0.1;                          // fixed boundary layer of Comparison B
  double u_o = 2.5;                          // preload voltage in xi (18) [V]
  double w_min = -5.0, w_max = 5.0;          // sat bounds of w (25)
  double theta_min = -5.0, theta_max = 5.0;  // sat bounds of theta (26)
  double rho_max = 0.1;                      // sat_{0,rho_max} (27)
  double varrho_max = 0.1;                   // sat_{0,varrho_max} (28)
  std::vector<FuzzyInputSets> fuzzy = {section5_fuzzy_sets(), section5_fuzzy_sets()};
  SafeguardMode safeguard = SafeguardMode::Off;
  double kappa =
      0.1;  // loop-gain bound of the safeguard, 0 < kappa < 2 (common/math/PAPER.md, "Period sweep": why 0.1)
  double g1_max = 4.0;   // configured upper bound of g1 for the safeguard
  double period = 1e-4;  // control period Ts [s] (used by the safeguard and the Q filter)
  RobustParams robust;   // all off: the law as printed
};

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
