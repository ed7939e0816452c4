# E1 drag: the roll rate under the handler's 25 N drag against the undisturbed walk, and slow steps
# (swing 0.35 s) under the drag. Sensor seeds 101-103 (evaluation; tuning used seeds 1-3).
# Run: quietstep sweep config/experiments/e1-drag.yaml
name: e1-drag
base: config/scenarios/e1-drag.yaml
out: out/experiments/e1-drag
columns: [fell, failure_time_s, failure_reason, mean_forward_speed_mps, rms_roll_rate_radps, rms_pitch_rate_radps, max_abs_roll_rad]
matrix:
  controller: [cmpc-fast, nmpc]
  swing:
    - {label: "0.30", controller_overrides.gait.swing_time: 0.3, controller_overrides.gait.stance_time: 0.3, controller_overrides.mpc.dt: 0.03}
    - {label: "0.35", controller_overrides.gait.swing_time: 0.35, controller_overrides.gait.stance_time: 0.35, controller_overrides.mpc.dt: 0.035}
  drag:
    - {label: "0", disturbances.drag.force: 0}
    - {label: "25", disturbances.drag.force: 25}
  sensors.seed: [101, 102, 103]
