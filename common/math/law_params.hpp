// The parameters of every control law (law.* of the configuration), as plain values: no Eigen and
// no law class, so that the configuration (common/config/experiment.hpp) and whatever reads it
// need neither. The laws that read them: adaptive_ilc_law.hpp (blf, unconstrained, fixed-layer),
// pd_ilc_law.hpp (pd-ilc); the registry that makes a law from them: law_factory.hpp.
#pragma once

#include <vector>

#include "math/fuzzy_sets.hpp"

namespace pam::math {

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

struct PdIlcParams {
  double kp = 1.0;           // learning gain on e1 [V/rad]
  double kd = 0.2;           // learning gain on e2 [V s/rad]
  double kp_fb = 10.0;       // feedback gain on e1 [V/rad]
  double kd_fb = 2.0;        // feedback gain on e2 [V s/rad]
  double q_cutoff_hz = 1.0;  // Q filter cut-off [Hz]; 0 = no filter
  double period = 1e-4;      // control period [s] (for the Q filter)
  double lambda = 2.0;       // for the diagnostic s and s_phi only
  double mu = 5.0;           // for the diagnostic s_phi only
};

// Which law of the registry (law_factory.hpp's table) law.name names.
enum class LawKind { Blf, Unconstrained, FixedLayer, PdIlc };

// The parameters of every law (each law reads its own member; the config fills all of them).
struct LawParams {
  LawKind kind = LawKind::Blf;
  AdaptiveLawParams adaptive;  // blf, unconstrained, fixed-layer
  PdIlcParams pd_ilc;          // pd-ilc (law.pd_ilc.*)
};

}  // namespace pam::math
