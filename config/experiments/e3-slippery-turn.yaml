# E3: the yaw-rate ramp on a mu = 0.15 floor for each controller.
# Run: quietstep sweep config/experiments/e3-slippery-turn.yaml; figure: /usr/bin/python3 tools/plot_e3.py
name: e3-slippery-turn
base: config/scenarios/e3-slippery-turn.yaml
out: out/experiments/e3
columns: [fell, failure_time_s, failure_reason, mean_yaw_rate_radps, max_abs_roll_rad, max_abs_pitch_rad]
matrix:
  controller: [cmpc-fixed, cmpc-fast, nmpc]
