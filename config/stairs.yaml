# Stair profile (for the stair issue): the quiet profile with stiffer joint damping for
# foothold accuracy — Kd 2 / 1 / 1 on hip / thigh / knee (the paper).
gait:
  type: trot
  swing_time: 0.286
  stance_time: 0.286
swing:
  apex_height: 0.08
  lift_fraction: 0.35
mpc:
  horizon: 24
  dt: 0.026
stance_gains: {kp: [10, 10, 10], kd: [2, 1, 1]}
swing_gains: {kp: [10, 10, 10], kd: [2, 1, 1]}
