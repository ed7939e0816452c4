# The experiments of the report (`quietstep report`, `make experiments`), in this order: each a sweep
# (config/experiments/), run into out/report/<id>/. docs/experiments.md's generated tables and figures
# are made from their results by tools/report.py; config/claims.yaml checks the claims on them.
experiments:
  - {id: basics, sweep: config/experiments/basics.yaml}
  - {id: estimation, sweep: config/experiments/estimation.yaml}
  - {id: e1, sweep: config/experiments/e1-balance.yaml}
  - {id: e1-push, sweep: config/experiments/e1-push.yaml}
  - {id: e1-drag, sweep: config/experiments/e1-drag.yaml}
  - {id: e2, sweep: config/experiments/e2-noise.yaml}
  - {id: e3, sweep: config/experiments/e3-slippery-turn.yaml}
  - {id: e4, sweep: config/experiments/e4-terrain.yaml}
  - {id: e4-camera, sweep: config/experiments/e4-camera.yaml}
  - {id: e4-low-friction, sweep: config/experiments/e4-low-friction.yaml}
  - {id: e5-stairs, sweep: config/experiments/e5-stairs.yaml}
  - {id: e5-course, sweep: config/experiments/e5-course.yaml}
  - {id: e5-variants, sweep: config/experiments/e5-variants.yaml}
