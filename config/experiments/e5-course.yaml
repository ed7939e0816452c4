# E5 course: the guide-dog course (stairs up, pause, landing, pause, ramp down) on 20 evaluation
# seeds (101-120), each jittering the stair dimensions and the start pose (sim/terrain.h) and
# drawing the sensor noise (IMU, encoders, foot forces, depth camera) from the same seed. The stair
# behaviour was tuned on terrain seeds 1-10 x sensor seeds 1-5 (config/experiments/e5-course-tuning.yaml).
# Run: quietstep sweep config/experiments/e5-course.yaml (or quietstep report)
name: e5-course
base: config/scenarios/e5-course.yaml
out: out/experiments/e5-course
columns: [course_completed, fell, failure_reason, failure_time_s, final_x_m, max_trunk_z_m, stair_pauses, side_touchdowns, final_stair_phase, max_abs_roll_rad, max_abs_pitch_rad]
matrix:
  seed:
    - {label: "101", terrain.seed: 101, sensors.seed: 101}
    - {label: "102", terrain.seed: 102, sensors.seed: 102}
    - {label: "103", terrain.seed: 103, sensors.seed: 103}
    - {label: "104", terrain.seed: 104, sensors.seed: 104}
    - {label: "105", terrain.seed: 105, sensors.seed: 105}
    - {label: "106", terrain.seed: 106, sensors.seed: 106}
    - {label: "107", terrain.seed: 107, sensors.seed: 107}
    - {label: "108", terrain.seed: 108, sensors.seed: 108}
    - {label: "109", terrain.seed: 109, sensors.seed: 109}
    - {label: "110", terrain.seed: 110, sensors.seed: 110}
    - {label: "111", terrain.seed: 111, sensors.seed: 111}
    - {label: "112", terrain.seed: 112, sensors.seed: 112}
    - {label: "113", terrain.seed: 113, sensors.seed: 113}
    - {label: "114", terrain.seed: 114, sensors.seed: 114}
    - {label: "115", terrain.seed: 115, sensors.seed: 115}
    - {label: "116", terrain.seed: 116, sensors.seed: 116}
    - {label: "117", terrain.seed: 117, sensors.seed: 117}
    - {label: "118", terrain.seed: 118, sensors.seed: 118}
    - {label: "119", terrain.seed: 119, sensors.seed: 119}
    - {label: "120", terrain.seed: 120, sensors.seed: 120}
