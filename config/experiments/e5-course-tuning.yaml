# The seeds the stair behaviour was tuned on (not an evaluation): 10 terrain seeds (stair dimensions
# and the start pose, sim/terrain.h) x 5 sensor-noise seeds. The evaluation is e5-course.yaml.
# Run: quietstep sweep config/experiments/e5-course-tuning.yaml
name: e5-course-tuning
base: config/scenarios/e5-course.yaml
out: out/experiments/e5-course-tuning
columns: [course_completed, fell, failure_reason, failure_time_s, final_x_m, max_trunk_z_m, stair_pauses, side_touchdowns, final_stair_phase, max_abs_roll_rad, max_abs_pitch_rad]
matrix:
  terrain.seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
  sensors.seed: [1, 2, 3, 4, 5]
