# E3 turning on a slippery floor (a "soapy whiteboard", mu ~ 0.1-0.2; docs/references.md
# [terrain]): turning in place with the yaw-rate command ramped from 0 to 6 rad/s over 48 s, until the
# robot falls. The feet have contact priority in the model, so their friction coefficient is the
# contact's: mismatch.foot_friction sets the floor's slipperiness. The largest yaw rate held for
# a second before a fall is the experiment's result (tools/plot_e3.py).
name: e3-slippery-turn
controller: nmpc
profile: config/quiet.yaml
controller_overrides: {command_limits: {max_yaw_rate: 6.0}, friction_coefficient: 0.1}
scene: flat
duration: 50
command: [{t: 0, vx: 0, yaw_rate: 0}, {t: 48, vx: 0, yaw_rate: 6.0}]
mismatch: {foot_friction: 0.15}
