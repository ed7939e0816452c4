# The estimated state against ground truth: the quiet NMPC walking at 1.0 m/s for 20 s (the make-run
# demo). config/experiments/estimation.yaml varies the controller, the speed and the disturbances, and
# runs each on the Kalman filter and on the simulator's state.
name: estimation
controller: nmpc
profile: config/quiet.yaml
scene: flat
duration: 20
command: {vx: 1.0}
