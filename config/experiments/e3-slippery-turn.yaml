# E3: the yaw-rate ramp on a mu = 0.15 floor for each controller, told the floor's friction (0.1, the
# paper's set-up) and not told (the profile's 0.4, lowered by the controller after slips).
# Run: quietstep sweep config/experiments/e3-slippery-turn.yaml; figure: /usr/bin/python3 tools/plot_e3.py
name: e3-slippery-turn
base: config/scenarios/e3-slippery-turn.yaml
out: out/experiments/e3
columns: [fell, failure_time_s, failure_reason, mean_yaw_rate_radps, max_yaw_rate_held_1s_radps, slips, min_friction_estimate]
matrix:
  controller: [cmpc-fixed, cmpc-fast, nmpc]
  friction:
    - {label: told, controller_overrides.friction_coefficient: 0.1}
    - {label: untold, controller_overrides.friction_coefficient: 0.4}
