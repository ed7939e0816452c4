# E1 push sweep: survival of a 0.01 s sideways push at 1.2 m/s with the 25 N drag, over the push's
# force (100-400 N, the goal, and 500-800 N beyond it) and the phase of the trot cycle it lands in
# (12 phases, 0.05 s apart), for the NMPC and cmpc-fast (the convex MPC with the larger push tolerance
# in E1). Sensor seed 101 (evaluation: the pushes were first tried by hand on seed 1).
# Run: quietstep sweep config/experiments/e1-push.yaml (or quietstep report)
name: e1-push
base: config/scenarios/e1-push.yaml
out: out/experiments/e1-push
columns: [fell, failure_time_s, max_abs_roll_rad, rms_roll_rate_radps, mean_forward_speed_mps]
matrix:
  controller: [cmpc-fast, nmpc]
  force:
    - {label: "100", disturbances.push.force: [0, 100, 0]}
    - {label: "200", disturbances.push.force: [0, 200, 0]}
    - {label: "300", disturbances.push.force: [0, 300, 0]}
    - {label: "400", disturbances.push.force: [0, 400, 0]}
    - {label: "500", disturbances.push.force: [0, 500, 0]}
    - {label: "600", disturbances.push.force: [0, 600, 0]}
    - {label: "800", disturbances.push.force: [0, 800, 0]}
  phase:
    - {label: "00", disturbances.push.start: 3.00}
    - {label: "01", disturbances.push.start: 3.05}
    - {label: "02", disturbances.push.start: 3.10}
    - {label: "03", disturbances.push.start: 3.15}
    - {label: "04", disturbances.push.start: 3.20}
    - {label: "05", disturbances.push.start: 3.25}
    - {label: "06", disturbances.push.start: 3.30}
    - {label: "07", disturbances.push.start: 3.35}
    - {label: "08", disturbances.push.start: 3.40}
    - {label: "09", disturbances.push.start: 3.45}
    - {label: "10", disturbances.push.start: 3.50}
    - {label: "11", disturbances.push.start: 3.55}
  sensors.seed: [101]
