# Basic locomotion on flat ground: stand, trot in place, walk, turn (config/experiments/basics.yaml
# runs each motion with the convex-MPC baseline and the quiet NMPC). On the estimated state with the
# Go1-like sensors, as every run.
name: basics
controller: cmpc-fixed
profile: embedded
scene: flat
duration: 10
command: {vx: 0.0}
