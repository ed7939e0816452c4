# The Kalman filter's estimate against ground truth (the controller on one, then on the other; the
# sensors, delay and motors realistic in both), over the demo and the E1-like scenarios at the
# paper's slowest swing (config/quiet-swing0.3.yaml: 0.3 s, MPC 20 x 0.03 s).
# Run: quietstep sweep config/experiments/estimation.yaml (or quietstep report)
name: estimation
base: config/scenarios/estimation.yaml
out: out/experiments/estimation
columns: [fell, mean_forward_speed_mps, rms_roll_rate_radps, rms_pitch_rate_radps, max_abs_roll_rad, max_abs_pitch_rad, estimate_velocity_rms_error_mps, estimate_height_max_error_m, sensor_rejections]
matrix:
  case:
    - {label: cmpc-1.0, controller: cmpc-fixed, profile: embedded}
    - {label: quiet-1.0}
    - {label: slow-1.2, profile: config/quiet-swing0.3.yaml, command.vx: 1.2}
    - {label: slow-1.2-drag, profile: config/quiet-swing0.3.yaml, command.vx: 1.2, disturbances.drag: {force: 25, angle_deg: 45}}
    - {label: slow-1.2-drag-push, profile: config/quiet-swing0.3.yaml, command.vx: 1.2, disturbances.drag: {force: 25, angle_deg: 45}, disturbances.pushes: [{force: [0, 100, 0], start: 10, duration: 0.01}]}
    - {label: slow-1.2-drag-push-payload, profile: config/quiet-swing0.3.yaml, command.vx: 1.2, disturbances.drag: {force: 25, angle_deg: 45}, disturbances.pushes: [{force: [0, 100, 0], start: 10, duration: 0.01}], mismatch.payload_mass: 2}
  estimator:
    - {label: kalman, sensors.estimator: kalman}
    - {label: ground-truth, sensors.estimator: ground-truth}
