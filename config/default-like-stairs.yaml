# The fast-stepping baseline on stairs (E5): the default-like profile (config/default-like.yaml:
# 0.15 s trot, symmetric swing, Kp 20 / Kd 2) given the same perception as the stair profile
# (the map, terrain-aware footholds, swing clearance, body height and pitch from the terrain)
# but none of its stair choices: no guide-dog pauses, no four-beat stair walk, the flat apex.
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
terrain:
  perception: true
safety: {max_foot_height_spread: 0.4, power_limit: 1000}
