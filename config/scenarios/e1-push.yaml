# E1 push sweep: forward 1.2 m/s with the handler's 25 N drag (backward and upward at 45 deg), swing
# 0.3 s, and one sideways (+y) push of 0.01 s. config/experiments/e1-push.yaml sweeps its force and
# the moment it lands: 3.0 s into the walk plus k x 0.05 s, k = 0..11, the 12 phases of the 0.6 s
# trot cycle. Success = no fall in the 3 s after the push.
name: e1-push
controller: nmpc
profile: config/quiet.yaml
controller_overrides: {gait: {swing_time: 0.3, stance_time: 0.3}, mpc: {horizon: 20, dt: 0.03}}
scene: flat
duration: 6.6
command: {vx: 1.2}
disturbances:
  drag: {force: 25, angle_deg: 45}
  push: {force: [0, 100, 0], start: 3.0, duration: 0.01}
