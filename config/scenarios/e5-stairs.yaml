# E5 stairs: the paper's staircase (13 cm rise, 60 cm tread), three steps up to an 8 m landing (no drop within reach),
# 1.5 m ahead of the robot's start, seen by the simulated D435 (perception/depth_camera.h).
# The stair profile (config/stairs.yaml) walks at up to 0.6 m/s, slows before the stairs,
# pauses with its front feet on the first step and climbs on the handler's "go" (t = 8 s here).
# config/experiments/e5-stairs.yaml also runs the default-like baseline at 0.3 m/s.
name: e5-stairs
controller: nmpc
profile: config/stairs.yaml
duration: 25
command: {vx: 0.6}
camera: {enabled: true}
terrain: {type: stairs, start: 1.5, rise: 0.13, tread: 0.60, steps: 3, landing: 8.0}
operator:
  - {t: 8, command: go}
