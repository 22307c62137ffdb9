# The Section V experiment at 1 kHz (EtherCAT / DAQ rate) with the discrete-time safeguard on.
# At 1 ms the barrier law as printed chatters (valves clipped) or diverges (ideal valves);
# with the safeguard it is stable for about 120 iterations (common/math/PAPER.md: Period sweep), then the learning's
# high frequencies grow back. For long runs use robust-1khz.yaml (common/math/ROBUST_LEARNING.md).
trial:
  period: 0.001
law:
  name: blf
  safeguard:
    mode: cap
    kappa: 0.1
    g1_max: 4.0
# With plant.clock realtime (--set plant.clock=realtime): how the loop's processes are scheduled.
# pam-plant and pam-controller run SCHED_FIFO 80 with their memory locked, on the last CPU;
# pam-memory and pam-monitor keep to the others (tests/README.md: Real time). Without root (or the systemd
# units' LimitRTPRIO / LimitMEMLOCK) each service says what it was refused and runs anyway.
plant:
  realtime_priority: 80
  realtime_cpus: last
  lock_memory: true
