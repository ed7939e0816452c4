# E4: 3 terrains x 10 seeds x 3 controllers. Run: quietstep sweep config/experiments/e4-terrain.yaml
# Table: /usr/bin/python3 tools/plot_e4.py
name: e4-terrain
base: config/scenarios/e4-terrain.yaml
out: out/experiments/e4
columns: [fell, failure_time_s, failure_reason, mean_forward_speed_mps, max_abs_roll_rad, max_abs_pitch_rad]
matrix:
  controller: [cmpc-fixed, cmpc-fast, nmpc]
  terrain.type: [blocks, boxes, slippery]
  terrain.seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
