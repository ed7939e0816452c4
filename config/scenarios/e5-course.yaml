# E5 course: the paper's user-study course (flat, three 13/60 steps up, a 1.2 m landing, a ramp
# down at 0.16 rad, flat), with the stair dimensions and the robot's start pose relative to the
# course jittered from the seed (sim/terrain.h: rise ±1 cm, tread ±5 cm, ±0.1 m, ±5 cm, ±3°).
# The handler says "go" at the first step (t = 8 s) and on the landing (t = 28 s).
# config/experiments/e5-course.yaml runs it on 20 evaluation seeds.
name: e5-course
controller: nmpc
profile: config/stairs.yaml
duration: 48
command: {vx: 0.6}
camera: {enabled: true}
terrain: {type: course, seed: 1, start: 1.5, jitter: true}
operator:
  - {t: 8, command: go}
  - {t: 28, command: go}
