# E5 course: 50 randomised trials of the guide-dog course (stairs up, pause, landing, pause, ramp down):
# 10 terrain seeds (stair dimensions and the start pose, sim/terrain.h) x 5 sensor-noise seeds (IMU,
# encoders, foot forces and the depth camera).
# Run: quietstep sweep config/experiments/e5-course.yaml
name: e5-course
base: config/scenarios/e5-course.yaml
out: out/experiments/e5-course
columns: [fell, failure_reason, failure_time_s, final_x_m, max_trunk_z_m, stair_pauses, final_stair_phase, max_abs_roll_rad, max_abs_pitch_rad]
matrix:
  terrain.seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
  sensors.seed: [1, 2, 3, 4, 5]
