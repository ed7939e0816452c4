# E4 with the depth camera on: the walk of config/scenarios/e4-terrain.yaml (0.6 m/s for 12 s across
# a randomised strip 0.8 m ahead) with the quiet profile's camera variant (config/quiet-camera.yaml:
# footholds on steppable ground, preferring the floor to the top of an object).
# config/experiments/e4-camera.yaml runs it on the blocks and the boxes.
name: e4-camera
controller: nmpc
profile: config/quiet-camera.yaml
duration: 12
command: {vx: 0.6}
camera: {enabled: true}
terrain: {type: boxes, seed: 1}
