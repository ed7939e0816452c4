# The quiet profile (the paper's choices for flat ground), for --controller nmpc.
# Slow stepping: trot with 0.286 s swing (24 MPC steps of 0.026 s, as the paper's hardware
# set-up); 65 % of the swing on the descent; joint Kd 0.5 on every joint (a higher Kd made
# more motor noise on the robot). Keys not named here keep the embedded defaults
# (config/cmpc.yaml lists them).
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
  # Lock-step latency model: a solution is used from the tick after the one that
  # started it (a real-time MPC thread finishing within one 2 ms tick).
  latency: 0.002
stance_gains: {kp: [10, 10, 10], kd: [0.5, 0.5, 0.5]}
swing_gains: {kp: [10, 10, 10], kd: [0.5, 0.5, 0.5]}
# A foot that has not met the ground at its scheduled touchdown keeps descending at 0.3 m/s (up to
# 5 cm, 80 ms) instead of being counted on as a support (planning/footstep_planner.h).
contact_detection: {late_descent_speed: 0.3}
# The handler's pull: the disturbance observer estimates the steady force on the trunk and the
# footholds move by h f / (m g - f_z) (25 N at 45 deg: 6.5 cm back), so that the support diagonal
# holds it without rolling the trunk at every step (planning/foothold_planner.h). The first 6 N are
# the estimate's bias (joint friction) and move nothing; the estimate follows with a 2 s time constant
# (bandwidth 0.5), so a push or the landings after it, which the steady moment balance does not
# describe, move the feet little; the MPC and the WBIC do not plan with the force (with the late
# descent that rolled the trunk more: docs/experiments.md).
disturbance_observer: {enabled: true, plan_with_force: false, bandwidth: 0.5}
foothold: {external_force_gain: 1, external_force_dead_band: 6}
# The swing feet follow their paths closely: the WBIC's swing-foot task nearly critically damped (kp
# 1000 /s^2, kd 60 /s, damping ratio 0.95). With the embedded 500 / 10 (ratio 0.22) a foot overshot its
# apex by 1 cm and landed up to 2 cm late at 1.2 m/s, caught by the late descent at 0.3 m/s: touchdowns
# at 0.30 m/s on average at 1.0 m/s, 0.19 with these gains (1500 / 75 gave 0.16 but rolled the trunk
# more turning on a mu 0.3 floor). These are the WBIC's task gains (its feedforward torque), not the
# joints' Kd 0.5 above.
wbic:
  foot: {kp: [1000, 1000, 1000], kd: [60, 60, 60]}
