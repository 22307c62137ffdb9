# The gateway driving the emulated rig (pam-rig-emulator) over Modbus TCP on 127.0.0.1:
#   deploy/pamctl run --emulator --config deploy/experiments/gateway-emulator.yaml
# For a real rig, copy this file, set gateway.host/port/unit_id and the register map and scaling
# of your I/O module (README "Running on a real rig"), and drop --emulator.
# Every key, with unit and accepted range: pam-sim --print-config
rig: emulated-rig
trial:
  duration: 7.0
  period: 0.005        # 200 Hz: what one Modbus TCP round trip per period sustains with margin (README)
  iterations: 15
  seed: 1
law:
  name: blf
  safeguard:
    mode: cap          # the discrete-time safeguard: the law as printed diverges at Ts >= 1 ms
    kappa: 0.1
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
  safe_output: preload
