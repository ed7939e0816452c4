# E4 low friction: a floor of mu 0.3 (unannounced) x 0.6-1.2 m/s x straight and turning at
# +-1 rad/s, per controller, sensor seeds 101-102 (evaluation: the slip detector and the friction
# estimate were tuned on seed 1 at mu 0.3, 0.8 m/s, and on the E4 plate's seeds 1-10).
# Run: quietstep sweep config/experiments/e4-low-friction.yaml (or quietstep report)
name: e4-low-friction
base: config/scenarios/e4-low-friction.yaml
out: out/experiments/e4-low-friction
columns: [fell, failure_time_s, failure_reason, mean_forward_speed_mps, mean_yaw_rate_radps, max_abs_roll_rad, slips, min_friction_estimate]
matrix:
  controller: [cmpc-fixed, cmpc-fast, nmpc]
  mismatch.foot_friction: [0.3]
  command.vx: [0.6, 0.8, 1.0, 1.2]
  command.yaw_rate: [0.0, 1.0, -1.0]
  sensors.seed: [101, 102]
