# E4: 3 terrains x 20 evaluation seeds (101-120) x 3 controllers. No tuning used these seeds.
# Run: quietstep sweep config/experiments/e4-terrain.yaml (or quietstep report)
name: e4-terrain
base: config/scenarios/e4-terrain.yaml
out: out/experiments/e4
columns: [fell, failure_time_s, failure_reason, mean_forward_speed_mps, max_abs_roll_rad, max_abs_pitch_rad, slips, min_friction_estimate]
matrix:
  controller: [cmpc-fixed, cmpc-fast, nmpc]
  terrain.type: [blocks, boxes, slippery]
  terrain.seed: [101, 102, 103, 104, 105, 106, 107, 108, 109, 110, 111, 112, 113, 114, 115, 116, 117, 118, 119, 120]
