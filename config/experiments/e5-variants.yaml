# E5 stair variants: the guide-dog course with other stair dimensions (the paper's variant set:
# 10-15 cm rise, 30-60 cm tread), not jittered, each with three sensor-noise seeds (101-103; the stair
# behaviour was tuned on sensor seeds 1-5 of the paper's dimensions).
# Run: quietstep sweep config/experiments/e5-variants.yaml
name: e5-variants
base: config/scenarios/e5-course.yaml
out: out/experiments/e5-variants
columns: [course_completed, fell, failure_reason, failure_time_s, final_x_m, max_trunk_z_m, stair_pauses, side_touchdowns, final_stair_phase, max_abs_roll_rad, max_abs_pitch_rad]
matrix:
  terrain.jitter: [false]
  terrain.rise: [0.10, 0.13, 0.15]
  terrain.tread: [0.30, 0.45, 0.60]
  sensors.seed: [101, 102, 103]
