# Basic locomotion: the convex-MPC baseline (embedded defaults: trot 0.25 s) and the quiet NMPC
# (config/quiet.yaml) standing, trotting in place, walking at 0.5 and 1.0 m/s and turning at 1 rad/s.
# Run: quietstep sweep config/experiments/basics.yaml (or quietstep report)
name: basics
base: config/scenarios/basics.yaml
out: out/experiments/basics
columns: [fell, mean_forward_speed_mps, mean_yaw_rate_radps, rms_roll_rate_radps, rms_pitch_rate_radps, max_abs_roll_rad, max_abs_pitch_rad, max_height_error_m, horizontal_drift_m]
matrix:
  controller:
    - {label: cmpc-fixed, controller: cmpc-fixed, profile: embedded}
    - {label: nmpc, controller: nmpc, profile: config/quiet.yaml}
  motion:
    - {label: stand, stand: true, duration: 5}
    - {label: in-place, command.vx: 0.0}
    - {label: "0.5", command.vx: 0.5}
    - {label: "1.0", command.vx: 1.0}
    - {label: turn, command.vx: 0.0, command.yaw_rate: 1.0}
    - {label: "0.5+turn", command.vx: 0.5, command.yaw_rate: 1.0}
