# A fast-stepping "default-like" baseline for the noise and smoothness experiment (E2): what
# the Go1's stock trot does, as far as it is published (docs/references.md [go1-gait]), run by
# the same NMPC + WBIC so that only the profile differs from config/quiet.yaml:
# - short, fast steps: swing and stance 0.15 s (a 3.3 Hz trot; Go1 RL deployments use 2-4 Hz, 3 Hz default);
# - symmetric swing timing: half the swing rising, half descending (the quiet profile descends for 65 %);
# - foot raise 0.08 m (Unitree's default footRaiseHeight);
# - stiffer joints: Kp 20, Kd 2 on every joint (4x the quiet profile's Kd; walk-these-ways uses Kp 20);
# - MPC 20 x 0.02 s (the horizon must cover a swing; the NMPC runs as fast as possible as for the quiet profile).
gait:
  type: trot
  swing_time: 0.15
  stance_time: 0.15
swing:
  apex_height: 0.08
  lift_fraction: 0.5
mpc:
  horizon: 20
  dt: 0.02
  latency: 0.002
stance_gains: {kp: [20, 20, 20], kd: [2, 2, 2]}
swing_gains: {kp: [20, 20, 20], kd: [2, 2, 2]}
