# The stair profile: the quiet profile (config/quiet.yaml) with perception on. Depth frames
# build the elevation map; footholds move to steppable ground (never on a stair edge), swing
# feet clear the terrain between lift-off and touchdown, and the body's height and pitch follow
# the ground under the feet. The guide-dog behaviour (behavior/stair_guide.h) slows down
# before the first step, stops about 30 cm before it, steps on with the stair walk, pauses with both
# front feet on it, climbs on "go", pauses on the top landing before the down-ramp, and descends
# on "go"; on the way it squares up to the edge ahead (the heading estimate drifts). On the stairs the joint gains are the
# paper's stair gains: Kd 2 / 1 / 1 on hip / thigh / knee (foothold accuracy matters more than
# motor noise there); on flat ground the quiet gains (Kd 0.5).
gait:
  type: trot
  swing_time: 0.286
  stance_time: 0.286
swing:
  apex_height: 0.11   # above the higher of lift-off, touchdown and the terrain between (8 cm stumbled on risers)
  lift_fraction: 0.35
  step_up_delay: 0.15
mpc:
  horizon: 24
  dt: 0.026
  latency: 0.002
stance_gains: {kp: [10, 10, 10], kd: [0.5, 0.5, 0.5]}
swing_gains: {kp: [10, 10, 10], kd: [0.5, 0.5, 0.5]}
terrain:
  perception: true
  stair_guide: true
  foothold_search: {search_radius: 0.10}
  guide: {approach_distance: 1.0, approach_speed: 0.35, step_on_distance: 0.45, climb_speed: 0.2, descend_speed: 0.2}
  # On the stairs a four-beat walk (three feet down): the trot rolled over its diagonal with the
  # body pitched up on the first step in simulation.
  stair_gait: {type: walk, swing_time: 0.25}
  # On the stairs every stance foot keeps at least 10 N in the MPC: unloaded, a front foot near a
  # nosing slid off it when the first rear foot lifted.
  stair_min_normal_force: 10
  stair_stance_gains: {kp: [10, 10, 10], kd: [2, 1, 1]}
  stair_swing_gains: {kp: [10, 10, 10], kd: [2, 1, 1]}
# Two feet on the second step and two on the floor are 26 cm apart; power peaks on a step up.
safety: {max_foot_height_spread: 0.4, power_limit: 1000}
# The handler's pull: as in config/quiet.yaml, the footholds hold the estimated steady force on the
# trunk (planning/foothold_planner.h), with the same slow estimate; the MPC and the WBIC do not plan with it.
disturbance_observer: {enabled: true, plan_with_force: false, bandwidth: 0.5}
foothold: {external_force_gain: 1, external_force_dead_band: 6}
