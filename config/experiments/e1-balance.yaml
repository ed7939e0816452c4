# E1: cmpc-fixed, cmpc-fast and nmpc at swing 0.2 / 0.25 / 0.3 s (MPC step 0.02 / 0.025 /
# 0.03 s, horizon 20), 1.2 m/s, 25 N drag, 100 N push. Run: quietstep sweep config/experiments/e1-balance.yaml
name: e1-balance
base: config/scenarios/e1-balance.yaml
out: out/experiments/e1
matrix:
  controller: [cmpc-fixed, cmpc-fast, nmpc]
  swing:
    - {label: "0.20", controller_overrides.gait.swing_time: 0.2, controller_overrides.gait.stance_time: 0.2, controller_overrides.mpc.dt: 0.02}
    - {label: "0.25", controller_overrides.gait.swing_time: 0.25, controller_overrides.gait.stance_time: 0.25, controller_overrides.mpc.dt: 0.025}
    - {label: "0.30", controller_overrides.gait.swing_time: 0.3, controller_overrides.gait.stance_time: 0.3, controller_overrides.mpc.dt: 0.03}
