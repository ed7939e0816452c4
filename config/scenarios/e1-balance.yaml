# E1 balance (the paper's "Comparison of our MPC and convex MPC"): forward 1.2 m/s with the
# handler's 25 N drag at the harness (backward and upward at 45 deg) and a 100 N x 0.01 s
# sideways push 10 s into the walk. config/experiments/e1-balance.yaml sweeps the controllers
# and swing times over this scenario.
name: e1-balance
controller: nmpc
profile: config/quiet.yaml
controller_overrides: {gait: {swing_time: 0.3, stance_time: 0.3}, mpc: {horizon: 20, dt: 0.03}}
scene: flat
duration: 20
command: {vx: 1.2}
disturbances:
  drag: {force: 25, angle_deg: 45}
  pushes: [{force: [0, 100, 0], start: 10, duration: 0.01}]
