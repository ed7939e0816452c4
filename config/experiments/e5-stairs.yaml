# E5 stairs: stair profile vs the fast-stepping default-like baseline on the 13/60 staircase.
# Run: quietstep sweep config/experiments/e5-stairs.yaml; figures: /usr/bin/python3 tools/plot_e5.py
name: e5-stairs
base: config/scenarios/e5-stairs.yaml
out: out/experiments/e5-stairs
columns: [fell, failure_reason, final_x_m, max_trunk_z_m, stair_pauses, max_abs_roll_rad, max_abs_pitch_rad, rms_roll_rad, rms_pitch_rad, impact_noise_proxy_db, touchdown_speed_mean_mps]
matrix:
  profile:
    - {label: default-like, profile: config/default-like-stairs.yaml, command.vx: 0.3}
    - {label: stairs, profile: config/stairs.yaml}
