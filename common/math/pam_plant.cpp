#include "math/pam_plant.hpp"

#include <cmath>

#include "math/rng.hpp"
#include "math/saturation.hpp"

namespace pam::math {

DerivedConstants derive_constants(const PamParams& p) noexcept {
  DerivedConstants c;
  // After (6).
  c.h1 = 2.0 / p.J * p.alpha0 * p.r * p.r * (2.0 * p.alpha1 * p.eps0 + p.alpha2) / p.l0;
  c.h2 = -p.b_v / p.J;
  c.g1 = 2.0 / p.J * p.alpha0 * p.alpha_u * p.r * (p.alpha1 * p.eps0 * p.eps0 + p.alpha2 * p.eps0 + p.alpha3);
  c.g2 = 2.0 / p.J * p.alpha0 * p.alpha_u * p.r * p.alpha1 * (p.r / p.l0) * (p.r / p.l0);
  return c;
}

ValveVoltages valve_map(double u, const PamParams& p, const ValveLimits& limits) noexcept {
  ValveVoltages v;
  if (!std::isfinite(u)) {
    v.u_l = v.u_r = sat(p.u_o, limits.v_min, limits.v_max);
    v.clipped = true;
    return v;
  }
  // (1)
  return clamp_valves(p.u_o + p.alpha_u * u, p.u_o - p.alpha_u * u, limits, p.u_o);
}

ValveVoltages clamp_valves(double u_l, double u_r, const ValveLimits& limits, double safe) noexcept {
  ValveVoltages v;
  const double s = sat(safe, limits.v_min, limits.v_max);
  v.u_l = std::isfinite(u_l) ? sat(u_l, limits.v_min, limits.v_max) : s;
  v.u_r = std::isfinite(u_r) ? sat(u_r, limits.v_min, limits.v_max) : s;
  v.clipped = v.u_l != u_l || v.u_r != u_r;  // a NaN never equals its replacement
  return v;
}

PlantState pam_derivative(const PamParams& p, const DisturbanceParams& d, const PlantState& x, double u_l, double u_r,
                          double noise01) noexcept {
  // (2)-(4): P_i = alpha0 u_i; F_i = P_i (alpha1 eps_i^2 + alpha2 eps_i + alpha3) + alpha4
  // (alpha4 cancels in F1 - F2); J theta'' + b_v theta' = (F1 - F2) r + d_v.
  const double delta = p.r * x.x1 / p.l0;
  const double e1 = p.eps0 + delta;
  const double e2 = p.eps0 - delta;
  const double c1 = p.alpha1 * e1 * e1 + p.alpha2 * e1 + p.alpha3;
  const double c2 = p.alpha1 * e2 * e2 + p.alpha2 * e2 + p.alpha3;
  const double d_v = d.c0 + d.c1 * x.x1 * x.x1 * x.x2 * x.x2 + d.c2 * std::sin(x.x1) * x.x2 + d.c3 * sign(x.x1 * x.x2) +
                     d.c4 * noise01;
  PlantState dx;
  dx.x1 = x.x2;
  dx.x2 = (p.r * p.alpha0 * (u_l * c1 - u_r * c2) - p.b_v * x.x2 + d_v) / p.J;
  return dx;
}

PamPlant::PamPlant(PlantParams params) : p_(params) {}

void PamPlant::reset(std::uint64_t seed, std::uint64_t iteration) noexcept {
  seed_ = seed;
  iteration_ = iteration;
  const double rand2 = uniform01(seed, iteration, RandomStream::InitialState, 0);
  const double rand3 = uniform01(seed, iteration, RandomStream::InitialState, 1);
  x_.x1 = p_.initial_state.x1 + p_.initial_state.x1_spread * rand2;
  x_.x2 = p_.initial_state.x2 + p_.initial_state.x2_spread * rand3;
}

void PamPlant::step(double u_l, double u_r, double period, std::uint64_t sample) noexcept {
  const double rand1 = uniform01(seed_, iteration_, RandomStream::Disturbance, sample);
  const int n = p_.substeps < 1 ? 1 : p_.substeps;
  const double h = period / n;
  auto f = [&](const PlantState& s) { return pam_derivative(p_.pam, p_.disturbance, s, u_l, u_r, rand1); };
  auto add = [](const PlantState& a, const PlantState& b, double k) {
    return PlantState{a.x1 + k * b.x1, a.x2 + k * b.x2};
  };
  for (int i = 0; i < n; ++i) {
    const PlantState k1 = f(x_);
    const PlantState k2 = f(add(x_, k1, 0.5 * h));
    const PlantState k3 = f(add(x_, k2, 0.5 * h));
    const PlantState k4 = f(add(x_, k3, h));
    x_.x1 += h / 6.0 * (k1.x1 + 2.0 * k2.x1 + 2.0 * k3.x1 + k4.x1);
    x_.x2 += h / 6.0 * (k1.x2 + 2.0 * k2.x2 + 2.0 * k3.x2 + k4.x2);
  }
}

bool PamPlant::state_ok() const noexcept {
  return std::isfinite(x_.x1) && std::isfinite(x_.x2) && std::abs(x_.x1) <= p_.x1_limit &&
         std::abs(x_.x2) <= p_.x2_limit;
}

}  // namespace pam::math
