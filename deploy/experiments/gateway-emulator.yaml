# The gateway driving the emulated rig (pam-rig-emulator) over Modbus TCP on 127.0.0.1:
#   deploy/pamctl run --emulator --config deploy/experiments/gateway-emulator.yaml
# For a real rig, copy this file, set gateway.host/port/unit_id and the register map and scaling
# of your I/O module (common/rig/README.md), and drop --emulator.
# Every key, with unit and accepted range: pam-sim --print-config
rig: emulated_rig
trial:
  duration: 7.0
  period: 0.005        # 200 Hz: what one Modbus TCP round trip per period sustains with margin (common/rig/README.md, "How fast Modbus TCP polling goes")
  iterations: 15
  seed: 1
law:
  name: blf
  safeguard:
    mode: cap          # the discrete-time safeguard: the law as printed diverges at Ts >= 1 ms
    kappa: 0.3         # first iteration J 0.069 on the emulated rig (0.154 with 0.1)
  robust:              # the robust-learning variant (common/math/ROBUST_LEARNING.md), as robust-5ms.yaml:
    q_cutoff_hz: 5     # without it J crossed b_s at iteration 44 here; with it 200 iterations stay
    leakage: 0.001     # below b_s/4 (tests/bench/gateway_loop_bench)
plant:
  backend: gateway
  clock: realtime
  realtime_priority: 20  # SCHED_FIFO for plant, controller and emulator (as root; otherwise a warning)
gateway:
  host: 127.0.0.1
  port: 1502
  unit_id: 1
  response_timeout: 0.02
  valve_l_register: 0
  valve_r_register: 1
  valve_counts_per_volt: 3276.7   # 0-10 V on 0-32767
  angle_register: 0
  angle_encoding: int32
  angle_radians_per_count: 9.587379924285257e-05   # 2 pi / 65536: a 16-bit absolute encoder
  velocity_omega: 300                              # alpha-beta bandwidth: lag 2/omega = 6.7 ms
  sequence_register: 2
  # The module's own watchdog (common/rig/README.md, "The module's own watchdog"): pam-plant writes it
  # and the safe values at every connection and reads them back; the emulator's map is WAGO-like.
  module_watchdog: 0.2                 # [s] no write this long -> the module's outputs at the safe values
  module_watchdog_register: 4096       # WAGO 750-352's 0x1000
  module_watchdog_unit: 0.1            # [s per count]: 2 counts
  safe_l_register: 4098
  safe_r_register: 4099
  safe_output: preload                 # the tests' figures; a rehabilitation bench keeps the default, vent
