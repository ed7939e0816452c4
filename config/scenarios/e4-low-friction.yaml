# E4 low friction: walking for 12 s on a uniformly slippery floor the controller is not told about
# (it assumes its profile's friction_coefficient, 0.4, and lowers it after a slip:
# estimation/friction_estimator.h). The feet have contact priority in the model, so
# mismatch.foot_friction is the floor's coefficient. Success = no fall.
# config/experiments/e4-low-friction.yaml runs it over friction, speed and turning rate.
name: e4-low-friction
controller: nmpc
profile: config/quiet.yaml
scene: flat
duration: 12
command: {vx: 0.8}
mismatch: {foot_friction: 0.3}
