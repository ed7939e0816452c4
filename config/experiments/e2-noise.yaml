# E2: quiet vs default-like profile at 0.6 / 0.8 / 1.0 / 1.2 m/s, sensor seeds 101-103 (evaluation:
# the landing and the swing-foot gains of the quiet profile were tuned on seeds 1-3).
# Run: quietstep sweep config/experiments/e2-noise.yaml; figures: /usr/bin/python3 tools/plot_e2.py
name: e2-noise
base: config/scenarios/e2-noise.yaml
out: out/experiments/e2
columns: [fell, mean_forward_speed_mps, impact_noise_proxy_db, motor_noise_proxy_db, motor_damping_db, touchdown_speed_mean_mps, stride_length_m, step_frequency_hz, rms_roll_rate_radps, rms_pitch_rate_radps, vertical_accel_rms_mps2]
matrix:
  profile:
    - {label: default-like, profile: config/default-like.yaml}
    - {label: quiet, profile: config/quiet.yaml}
  speed:
    - {label: "0.6", command.vx: 0.6}
    - {label: "0.8", command.vx: 0.8}
    - {label: "1.0", command.vx: 1.0}
    - {label: "1.2", command.vx: 1.2}
  sensors.seed: [101, 102, 103]
