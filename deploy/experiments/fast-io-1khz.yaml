# The Section V experiment at 1 kHz (EtherCAT / DAQ rate) with the discrete-time safeguard on.
# At 1 ms the barrier law as printed chatters (valves clipped) or diverges (ideal valves);
# with the safeguard it is stable for about 120 iterations (README: Period sweep), then the learning's
# high frequencies grow back. For long runs use robust-1khz.yaml (common/math/ROBUST_LEARNING.md).
trial:
  period: 0.001
law:
  name: blf
  safeguard:
    mode: cap
    kappa: 0.1
    g1_max: 4.0
