# E2 noise and smoothness (the paper's "Hardware experiment results", here in simulation):
# steady walking at a constant speed on flat ground, no disturbance. The sweep
# config/experiments/e2-noise.yaml runs the quiet and the default-like profiles at
# 0.6 / 0.8 / 1.0 / 1.2 m/s; the impact-noise proxy is a simulation proxy in dB(rel).
name: e2-noise
controller: nmpc
profile: config/quiet.yaml
scene: flat
duration: 15
command: {vx: 1.0}
