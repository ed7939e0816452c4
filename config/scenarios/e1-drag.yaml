# E1 under the handler's drag alone (issue 15's goal 3): forward 1.2 m/s with the 25 N drag at the
# harness (backward and upward at 45 deg), no push. config/experiments/e1-drag.yaml sweeps the
# controllers, the swing time (0.30 and 0.35 s) and the drag (0 and 25 N) over this scenario: the
# roll rate under the drag against the undisturbed walk, and whether the slowest steps stand.
name: e1-drag
controller: nmpc
profile: config/quiet.yaml
controller_overrides: {gait: {swing_time: 0.3, stance_time: 0.3}, mpc: {horizon: 20, dt: 0.03}}
scene: flat
duration: 15
command: {vx: 1.2}
disturbances:
  drag: {force: 25, angle_deg: 45}
