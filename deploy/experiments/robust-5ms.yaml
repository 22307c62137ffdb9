# The proposed law (22)-(28) with the robust-learning variant, at 5 ms (200 Hz: what a Modbus TCP module
# sustains, see gateway-emulator.yaml): an experiment to leave running for hundreds of repetitions.
#   build/services/sim/pam-sim --config deploy/experiments/robust-5ms.yaml --iterations 1000
# The paper's gains are the built-in Section V values; only the safeguard and the robust keys differ.
# Why each is there and the figures of 1,000 iterations: common/math/ROBUST_LEARNING.md.
trial:
  duration: 7.0
  period: 0.005        # 5 ms
  iterations: 1000
  seed: 1
law:
  name: blf
  safeguard:
    mode: cap
    kappa: 0.3         # G = 0.3: iteration 1 J = 0.060 (kappa 0.1 gives 0.149, above b_s/2); 0.8 made
                       # rms u creep up over 1,000 iterations even with Q (measured)
    g1_max: 4.0
  robust:
    q_cutoff_hz: 5     # at 5 ms with G = 0.27 every frequency above ~17 Hz grows by up to 16 % per
                       # iteration without Q (ROBUST_LEARNING.md); 5 Hz keeps the motion
    leakage: 0.001
    dead_zone: 0
    learn_after: 0
    projection: false
