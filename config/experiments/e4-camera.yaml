# E4 with the depth camera on during flat walking: the blocks and the boxes x 20 evaluation seeds
# (101-120), the NMPC with config/quiet-camera.yaml. Tuning of the height weight used seeds 1-10.
# Run: quietstep sweep config/experiments/e4-camera.yaml (or quietstep report)
name: e4-camera
base: config/scenarios/e4-camera.yaml
out: out/experiments/e4-camera
columns: [fell, failure_time_s, failure_reason, mean_forward_speed_mps, max_abs_roll_rad, max_abs_pitch_rad]
matrix:
  terrain.type: [blocks, boxes]
  terrain.seed: [101, 102, 103, 104, 105, 106, 107, 108, 109, 110, 111, 112, 113, 114, 115, 116, 117, 118, 119, 120]
