# The paper's Section V experiment (these are also the built-in defaults).
# Every key, with unit and accepted range: pam-sim --print-config
rig: sim_rig
trial:
  duration: 7.0        # T [s]
  period: 0.0001       # Ts [s]: the only period at which blf as printed is stable for 50 iterations (common/math/PAPER.md, "Period sweep")
  iterations: 15
  seed: 1
reference:
  kind: cosine         # x1d = 0.5 cos(pi t / 2.5)
  amplitude: 0.5
  period: 5.0
law:
  name: blf
  lambda: 2
  mu: 5
  gamma1: 5
  gamma2: 1
  gamma3: 1
  gamma4: 0.01
  gamma5: 0.01
  b_s: 0.25
  eta: 0.1             # fixed-layer only
  bounds:              # not in the paper: chosen, see common/math/PAPER.md "Values the paper does not give"
    w_min: -5
    w_max: 5
    theta_min: -5
    theta_max: 5
    rho_max: 0.1
    varrho_max: 0.1
  fuzzy:
    x1: {centres: [-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5], width: 0.7}
    x2: {centres: [-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5], width: 0.7}
  safeguard:
    mode: "off"        # off reproduces the paper; cap or normalize for Ts >= 0.2 ms
    kappa: 0.1
    g1_max: 4.0
plant:
  backend: sim
  substeps: 1
valves:
  u_o: 2.5             # preload [V]
  alpha_u: 1.0
  v_min: 0.0           # proportional valves take 0-10 V
  v_max: 10.0
