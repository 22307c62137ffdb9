// The PAM joint: the physical model behind (1)-(6) with Table 1, the Section V disturbance,
// the valve mapping (1) with voltage limits, and an RK4 integrator with zero-order hold.
#pragma once

#include <cstdint>

namespace pam::math {

// Table 1, read as ERRATA.md says (k0 -> alpha0, k1..k3 -> alpha1..alpha3, k_u -> alpha_u,
// u_p -> u_o), plugged in as printed (r and l0 in cm, J in kg cm^2).
struct PamParams {
  double alpha0 = 0.9;  // pressure per valve volt (2)
  double alpha1 = 1.0;  // force coefficients (3)
  double alpha2 = 1.5;
  double alpha3 = 4.0;
  double alpha_u = 1.0;  // voltage distribution coefficient (1)
  double eps0 = 0.5;     // initial shrinking rate
  double b_v = 2.0;      // damping
  double r = 4.0;        // pulley radius [cm]
  double l0 = 20.0;      // initial muscle length [cm]
  double J = 10.0;       // moment of inertia [kg cm^2]
  double u_o = 2.5;      // preload voltage [V]
};

// The constants of (6): x2' = u_o h1 x1 + h2 x2 + (g1 + g2 x1^2) u + d_s.
struct DerivedConstants {
  double h1 = 0.0;
  double h2 = 0.0;
  double g1 = 0.0;
  double g2 = 0.0;
};
DerivedConstants derive_constants(const PamParams& p) noexcept;

struct ValveLimits {
  double v_min = 0.0;   // [V]
  double v_max = 10.0;  // [V]
};

struct ValveVoltages {
  double u_l = 0.0;
  double u_r = 0.0;
  bool clipped = false;  // at least one valve was clamped to its range
};

// (1): u_l = u_o + alpha_u u, u_r = u_o - alpha_u u, each clamped to [v_min, v_max].
// A non-finite u gives the safe output u = 0 (both valves at the preload) and clipped = true.
ValveVoltages valve_map(double u, const PamParams& p, const ValveLimits& limits) noexcept;
// The one valve clamp (valve_map, pam-plant whatever the sender did, the gateway before a write): each
// voltage clamped to [v_min, v_max], a non-finite one replaced by `safe` (itself clamped); clipped =
// a voltage was changed. Every "clipped" counter counts this flag.
ValveVoltages clamp_valves(double u_l, double u_r, const ValveLimits& limits, double safe) noexcept;

// Section V: d_v = c0 + c1 x1^2 x2^2 + c2 sin(x1) x2 + c3 sgn(x1 x2) + c4 rand1, d_s = d_v / J
// (ERRATA: evaluated at the current state; rand1 drawn anew every control period).
struct DisturbanceParams {
  double c0 = 2.0;
  double c1 = 0.5;
  double c2 = 0.8;
  double c3 = 0.2;
  double c4 = 0.2;
};

// Initial state of iteration k (plant.initial_state.*): [x1 + x1_spread rand2, x2 + x2_spread rand3].
struct InitialStateParams {
  double x1 = 0.7;  // x1_0 of the paper [rad]
  double x1_spread = 0.1;
  double x2 = -0.05;  // x2_0 [rad/s]
  double x2_spread = 0.05;
};

struct PlantParams {
  PamParams pam;
  ValveLimits valves;
  DisturbanceParams disturbance;
  InitialStateParams initial_state;
  int substeps = 1;         // RK4 steps per control period
  double x1_limit = 10.0;   // |x1| beyond this [rad] means the run diverged
  double x2_limit = 100.0;  // |x2| beyond this [rad/s] means the run diverged
};

struct PlantState {
  double x1 = 0.0;
  double x2 = 0.0;
};

// x' of the physical model from the two valve voltages. With u_l, u_r from (1) unclipped this
// equals (6); with a clamped valve it stays physical (each muscle sees its own pressure).
PlantState pam_derivative(const PamParams& p, const DisturbanceParams& d, const PlantState& x, double u_l, double u_r,
                          double noise01) noexcept;

class PamPlant {
 public:
  explicit PamPlant(PlantParams params);

  // Start of iteration `iteration` of run `seed`: the initial state from (seed, iteration).
  void reset(std::uint64_t seed, std::uint64_t iteration) noexcept;
  // Apply the valve voltages for one period (zero-order hold), integrating with RK4 in
  // `substeps` steps; rand1 of sample `sample` is held over the period. No allocation.
  void step(double u_l, double u_r, double period, std::uint64_t sample) noexcept;

  const PlantState& state() const noexcept { return x_; }
  // False once the state is not finite or beyond the configured limits.
  bool state_ok() const noexcept;
  const PlantParams& params() const noexcept { return p_; }

 private:
  PlantParams p_;
  PlantState x_;
  std::uint64_t seed_ = 0;
  std::uint64_t iteration_ = 0;
};

}  // namespace pam::math
