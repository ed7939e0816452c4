# E4 challenging terrain: walking blind at 0.6 m/s for 12 s across a randomised strip of
# terrain 0.8 m ahead (sim/terrain.h): scattered wooden blocks up to 5 cm, a pile of light,
# soft, movable cardboard boxes, or a slippery plate (mu 0.1). Success = no fall.
# config/experiments/e4-terrain.yaml runs 10 seeds of each terrain per controller.
name: e4-terrain
controller: nmpc
profile: config/quiet.yaml
duration: 12
command: {vx: 0.6}
terrain: {type: blocks, seed: 1}
