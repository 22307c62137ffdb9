#include "math/adaptive_ilc_law.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "math/pd_ilc_law.hpp"

namespace pam::math {

AdaptiveIlcLaw::AdaptiveIlcLaw(AdaptiveVariant variant, AdaptiveLawParams params)
    : variant_(variant), p_(std::move(params)), basis_(p_.fuzzy), rules_(basis_.rule_count()) {
  if (basis_.input_count() != 2)
    throw std::invalid_argument("the adaptive laws approximate f(x1, x2): the fuzzy system needs 2 inputs");
  phi_ = Eigen::VectorXd::Zero(rules_);
}

const char* AdaptiveIlcLaw::name() const noexcept {
  switch (variant_) {
    case AdaptiveVariant::Barrier: return "blf";
    case AdaptiveVariant::Unconstrained: return "unconstrained";
    case AdaptiveVariant::FixedLayer: return "fixed-layer";
  }
  return "?";
}

StepOutput AdaptiveIlcLaw::step(const StepInput& in, const double* prev, double* next) noexcept {
  const int n = profile_width();
  StepOutput out;
  if (non_finite_input(in, prev, next, n, out)) return out;  // the learned parameters carried over

  const TrackingError e = tracking_error(in.x1, in.x2, in.ref, p_.lambda);
  if (!have_s0_) {
    abs_s0_ = std::abs(e.s);
    have_s0_ = true;
  }
  // (12)-(13); Comparison B: s_eta = s - eta sat(s / eta).
  const double width = variant_ == AdaptiveVariant::FixedLayer ? p_.eta : boundary_width(abs_s0_, p_.mu, in.t);
  const double ratio = sat_ratio(e.s, width);
  const double s_l = e.s - width * ratio;

  // xi_k of (18), printed sign of the 4th entry (ERRATA).
  // Written into the member (as phi_ is), so last_loop_gain() can read it without a copy here.
  xi_ << p_.lambda * e.e2 - in.ref.x1dd, p_.u_o * in.x1, in.x2, s_l - e.s;
  const Eigen::Vector4d& xi = xi_;
  const double chi[2] = {in.x1, in.x2};
  basis_.evaluate(chi, phi_);  // varphi(x_k), (8)

  // Learning factor and feedback gain: the barrier law (23)-(28) vs. Comparisons A and B.
  double factor = 1.0;      // varpi1/varpi2^3 in (25)-(26)
  double abs_factor = 1.0;  // varpi1/|varpi2|^3 in (27)-(28)
  double feedback = p_.gamma1;
  double u2_sign = 1.0;  // varpi2/|varpi2| in (24)
  if (variant_ == AdaptiveVariant::Barrier) {
    const BarrierTerms b = barrier_terms(s_l, p_.b_s);
    const double v2_cubed = b.varpi2 * b.varpi2 * b.varpi2;
    if (p_.safeguard == SafeguardMode::Off) {
      factor = b.varpi1 / v2_cubed;
      abs_factor = b.varpi1 / std::abs(v2_cubed);
      feedback = p_.gamma1 * b.varpi2;
      u2_sign = sign(b.varpi2);
    } else {
      // G = Ts g1_max F (gamma2 |xi|^2 + gamma3 |phi|^2 + gamma5) = F / f_max.
      const double excitation = p_.gamma2 * xi.squaredNorm() + p_.gamma3 * phi_.squaredNorm() + p_.gamma5;
      const double f_max = p_.kappa / (p_.period * p_.g1_max * excitation);
      const double inf = std::numeric_limits<double>::infinity();
      // Past the barrier (reachable only in discrete time) the sample counts as on it.
      const double f = b.varpi2 > 0.0 ? b.varpi1 / v2_cubed : inf;
      double capped = 0.0;
      if (p_.safeguard == SafeguardMode::Cap) {
        capped = std::min(f, f_max);
      } else {
        capped = std::isfinite(f) ? f / (1.0 + f / f_max) : f_max;
      }
      if (!std::isfinite(capped)) capped = 0.0;
      factor = abs_factor = capped;
      feedback = p_.gamma1 * std::max(b.varpi2, 0.0);
      u2_sign = 1.0;
    }
  }
  last_factor_ = factor;

  // The error the learning laws see: s_phi as printed; with the robust variant, nothing before
  // learn_after and the continuous dead zone s_phi - delta sat(s_phi / delta).
  double s_learn = s_l;
  if (in.t < p_.robust.learn_after) {
    s_learn = 0.0;
  } else if (p_.robust.dead_zone > 0.0) {
    s_learn = s_l - p_.robust.dead_zone * sat_ratio(s_l, p_.robust.dead_zone);
  }

  const Eigen::Map<const Eigen::Vector4d> w_prev(prev);
  const Eigen::Map<const Eigen::VectorXd> theta_prev(prev + 4, rules_);
  const double rho_prev = prev[4 + rules_];
  const double varrho_prev = prev[5 + rules_];
  Eigen::Map<Eigen::Vector4d> w(next);
  Eigen::Map<Eigen::VectorXd> theta(next + 4, rules_);

  // (25) / (62) / (69): w_k = sat(w_{k-1}) + F gamma2 s xi.
  w = w_prev.cwiseMax(p_.w_min).cwiseMin(p_.w_max) + (factor * p_.gamma2 * s_learn) * xi;
  // (26) / (63) / (70): theta_k = sat(theta_{k-1}) + F gamma3 s varphi.
  theta = theta_prev.cwiseMax(p_.theta_min).cwiseMin(p_.theta_max) + (factor * p_.gamma3 * s_learn) * phi_;
  if (p_.robust.projection) {
    w = w.cwiseMax(p_.w_min).cwiseMin(p_.w_max);
    theta = theta.cwiseMax(p_.theta_min).cwiseMin(p_.theta_max);
  }
  // (23) / (60) / (67), with w_k and theta_k of this same sample.
  const double u1 = -feedback * s_l - w.dot(xi) - theta.dot(phi_);
  // (27) / (64) / (71), using |u_1,k| of this sample.
  const double x1sq = in.x1 * in.x1;
  double rho = sat(rho_prev, 0.0, p_.rho_max) + abs_factor * p_.gamma4 * std::abs(s_learn) * x1sq * std::abs(u1);
  // (28) / (65) / (72).
  double varrho = sat(varrho_prev, 0.0, p_.varrho_max) + abs_factor * p_.gamma5 * std::abs(s_learn);
  if (p_.robust.projection) {
    rho = sat(rho, 0.0, p_.rho_max);
    varrho = sat(varrho, 0.0, p_.varrho_max);
  }
  next[4 + rules_] = rho;
  next[5 + rules_] = varrho;
  // (24) / (61) / (68).
  const double u2 = -u2_sign * (rho * x1sq * std::abs(u1) + varrho) * ratio;

  out.e1 = e.e1;
  out.e2 = e.e2;
  out.s = e.s;
  out.s_layer = s_l;
  out.width = width;
  out.u1 = u1;
  out.u2 = u2;
  out.u = u1 + u2;  // (22) / (59) / (66)
  return out;
}

void AdaptiveIlcLaw::end_iteration(double* profile, std::size_t samples) noexcept {
  const auto width = static_cast<std::size_t>(profile_width());
  if (p_.robust.leakage > 0.0) {
    // Sigma-modification between iterations: every learned value decays towards the prior 0.
    const double keep = 1.0 - p_.robust.leakage;
    for (std::size_t i = 0; i < samples * width; ++i) profile[i] *= keep;
  }
  if (p_.robust.q_cutoff_hz > 0.0) {
    // The ILC robustness filter: each column (w_j, theta_j, rho, varrho) along the time axis.
    for (std::size_t c = 0; c < width; ++c)
      zero_phase_lowpass(profile + c, samples, width, p_.robust.q_cutoff_hz, p_.period);
  }
}

}  // namespace pam::math
