# The quiet profile at the paper's slowest E1 setting: swing 0.3 s, MPC horizon 20 x 0.03 s.
# Used by the NMPC closed-loop tests and docs/experiments.md (the rest as config/quiet.yaml).
gait:
  type: trot
  swing_time: 0.3
  stance_time: 0.3
swing:
  apex_height: 0.08
  lift_fraction: 0.35
mpc:
  horizon: 20
  dt: 0.03
  # Lock-step latency model: a solution is used from the tick after the one that
  # started it (a real-time MPC thread finishing within one 2 ms tick).
  latency: 0.002
stance_gains: {kp: [10, 10, 10], kd: [0.5, 0.5, 0.5]}
swing_gains: {kp: [10, 10, 10], kd: [0.5, 0.5, 0.5]}
# A foot that has not met the ground at its scheduled touchdown keeps descending at 0.3 m/s (up to
# 5 cm, 80 ms) instead of being counted on as a support (planning/footstep_planner.h).
contact_detection: {late_descent_speed: 0.3}
