# The claims of the paper (Yu, Hwang et al., arXiv 2505.11808) and the goals of the project, each a
# check on an experiment of config/report.yaml (experiments/claims.h explains the fields). `quietstep
# claims` evaluates them; `quietstep report` writes the table into docs/experiments.md.
#   status: met  - holds today; a run where it does not is a regression (quietstep claims fails)
#   status: open - not reached yet; it stays here with its measured value, never removed or loosened
#   source: paper (a claim of the paper), goal (a goal of an issue), guard (a measured floor that
#           keeps a result from silently getting worse; not a goal)
#   smoke:  the runs CI checks it on (tests/experiments/test_claims_smoke.cpp), for met claims
claims:
  # ---- basic locomotion and the estimator (the project's first issues)
  - id: basics-no-fall
    source: goal
    claim: "Both controllers stand, trot in place, walk at 0.5 and 1.0 m/s and turn at 1 rad/s without falling"
    experiment: basics
    check: all
    metric: fell
    op: "=="
    threshold: 0
    status: met
    smoke: {motion: "1.0"}
  - id: basics-speed-within-10-percent
    source: goal
    claim: "At 1.0 m/s both controllers walk within 10 % of the commanded speed (lower bound)"
    experiment: basics
    where: {motion: "1.0"}
    check: all
    metric: mean_forward_speed_mps
    op: ">="
    threshold: 0.9
    status: met
    smoke: {motion: "1.0"}
  - id: estimation-velocity-error
    source: goal
    claim: "On every scenario the Kalman filter's body velocity is within 0.03 m/s RMS of the truth"
    experiment: estimation
    where: {estimator: kalman}
    check: all
    metric: estimate_velocity_rms_error_mps
    op: "<="
    threshold: 0.03
    status: met
    smoke: {case: quiet-1.0}
  - id: estimation-speed-as-on-truth
    source: goal
    claim: "On the estimate the demo walks within 0.5 % of its speed on ground truth"
    experiment: estimation
    where: {case: quiet-1.0}
    check: ratio
    metric: mean_forward_speed_mps
    a: {estimator: kalman}
    b: {estimator: ground-truth}
    op: "<="
    threshold: 1.005
    status: met
    smoke: {case: quiet-1.0}
  # ---- E1 balance: 1.2 m/s, 25 N drag, 100 N push
  - id: e1-nmpc-does-not-fall
    source: paper
    claim: "The NMPC keeps its balance at every swing time (0.2, 0.25, 0.3 s) under the drag and the push"
    experiment: e1
    where: {controller: nmpc}
    check: all
    metric: fell
    op: "=="
    threshold: 0
    status: met
    smoke: {swing: "0.30"}
  - id: e1-nmpc-peak-roll-under-half-cmpc-fixed
    source: paper
    claim: "At every swing time the NMPC's peak roll is under half that of the fixed-rate convex MPC"
    experiment: e1
    check: ratio
    metric: max_abs_roll_rad
    group_by: [swing]
    a: {controller: nmpc}
    b: {controller: cmpc-fixed}
    op: "<="
    threshold: 0.5
    status: met
    smoke: {swing: "0.30"}
  - id: e1-nmpc-pitch-rate-under-half-cmpc-fixed-slow
    source: paper
    claim: "With the slowest steps (swing 0.3 s) the NMPC's RMS pitch rate is under half that of the fixed-rate convex MPC"
    experiment: e1
    where: {swing: "0.30"}
    check: ratio
    metric: rms_pitch_rate_radps
    a: {controller: nmpc}
    b: {controller: cmpc-fixed}
    op: "<="
    threshold: 0.5
    status: met
    smoke: {swing: "0.30"}
  - id: e1-cmpc-fixed-falls-slow
    source: paper
    claim: "The fixed-rate convex MPC loses its balance with slow steps (swing 0.3 s) under the drag and the push"
    experiment: e1
    where: {controller: cmpc-fixed, swing: "0.30"}
    check: all
    metric: fell
    op: "=="
    threshold: 1
    # Holds in the report of 163c672 (cmpc-fixed falls at 0.30 s swing) but did not at 3655f99: the
    # change was slip handling, which the baseline shares. Kept open until it holds for a reason.
    status: open
  - id: e1-cmpc-fast-steadier-than-cmpc-fixed
    source: paper
    claim: "Run as fast as possible, the convex MPC rolls less than at the fixed rate, at every swing time"
    experiment: e1
    check: ratio
    metric: max_abs_roll_rad
    group_by: [swing]
    a: {controller: cmpc-fast}
    b: {controller: cmpc-fixed}
    op: "<"
    threshold: 1.0
    status: met  # worst 0.976 (swing 0.20) since the quiet profiles' damped swing-foot task, report of 4927b17
  # ---- E1 drag: 1.2 m/s under the handler's 25 N drag alone, against the undisturbed walk
  - id: e1-drag-nmpc-roll-1.5x
    source: goal
    claim: "Under the 25 N drag the NMPC's RMS roll rate (swing 0.3 s, 1.2 m/s) is at most 1.5 times the undisturbed walk's"
    experiment: e1-drag
    where: {controller: nmpc, swing: "0.30"}
    check: ratio
    metric: rms_roll_rate_radps
    group_by: [sensors.seed]
    a: {drag: "25"}
    b: {drag: "0"}
    op: "<="
    threshold: 1.5
    status: met
    smoke: {controller: nmpc, swing: "0.30", sensors.seed: "101"}
  - id: e1-drag-nmpc-slow-steps
    source: goal
    claim: "Under the 25 N drag at 1.2 m/s the NMPC keeps its balance at swing times up to 0.35 s"
    experiment: e1-drag
    where: {controller: nmpc, drag: "25"}
    check: all
    metric: fell
    op: "=="
    threshold: 0
    status: met
    smoke: {controller: nmpc, swing: "0.35", drag: "25", sensors.seed: "101"}
  # ---- E1 pushes: 1.2 m/s, 25 N drag, a sideways push of 100-800 N x 0.01 s at 12 phases of the trot
  - id: e1-push-nmpc-100-400
    source: goal
    claim: "At 1.2 m/s with the drag the NMPC survives sideways pushes of 100-400 N x 0.01 s landing at any of 12 phases of the trot cycle"
    experiment: e1-push
    where: {controller: nmpc, force: ["100", "200", "300", "400"]}
    check: all
    metric: fell
    op: "=="
    threshold: 0
    status: met
    smoke: {controller: nmpc, force: "400", phase: "06"}
  - id: e1-push-nmpc-as-tolerant-as-cmpc-fast
    source: goal
    claim: "The NMPC survives every push (100-800 N, 12 phases) that the convex MPC (cmpc-fast) survives"
    experiment: e1-push
    check: difference
    metric: fell
    group_by: [force, phase]
    a: {controller: nmpc}
    b: {controller: cmpc-fast}
    op: "<="
    threshold: 0
    status: met  # 84 of 84 against cmpc-fast's 83 of 84, report of b577d7b
    smoke: {force: "600", phase: "06"}
  - id: e1-push-nmpc-third-of-cmpc-roll
    source: goal
    claim: "Under every push of 100-400 N the NMPC's peak roll is at most a third of the convex MPC's (cmpc-fast) under the same push"
    experiment: e1-push
    where: {force: ["100", "200", "300", "400"]}
    check: ratio
    metric: max_abs_roll_rad
    group_by: [force, phase]
    a: {controller: nmpc}
    b: {controller: cmpc-fast}
    op: "<="
    threshold: 0.334
    status: open
  # ---- E2 noise: the quiet profile against the default-like (fast-stepping) profile
  - id: e2-quiet-10-db
    source: paper
    claim: "The quiet profile is 10 dB(rel) quieter than the default controller at every speed (impact proxy)"
    experiment: e2
    check: difference
    metric: impact_noise_proxy_db
    group_by: [speed, sensors.seed]
    a: {profile: quiet}
    b: {profile: default-like}
    op: "<="
    threshold: -10
    status: open
  - id: e2-quiet-4.5-db-floor
    source: guard
    claim: "The quiet profile stays at least 4.5 dB(rel) quieter than the default-like profile at every speed"
    experiment: e2
    check: difference
    metric: impact_noise_proxy_db
    group_by: [speed, sensors.seed]
    a: {profile: quiet}
    b: {profile: default-like}
    op: "<="
    threshold: -4.5
    status: met
    smoke: {speed: "1.0", sensors.seed: "101"}
  - id: e2-touchdown-mean-0.2
    source: goal
    claim: "At 1.0 m/s the quiet profile's feet touch down at 0.2 m/s or less on average (issue 16)"
    experiment: e2
    where: {profile: quiet, speed: "1.0"}
    check: all
    metric: touchdown_speed_mean_mps
    op: "<="
    threshold: 0.2
    status: met  # worst 0.188 on seeds 101-103 with the damped swing-foot task (0.302 before), report of 4927b17
    smoke: {profile: quiet, speed: "1.0", sensors.seed: "101"}
  - id: e2-touchdown-p95-0.35
    source: goal
    claim: "At 1.0 m/s 95 % of the quiet profile's touchdowns are at 0.35 m/s or less (issue 16)"
    experiment: e2
    where: {profile: quiet, speed: "1.0"}
    check: all
    metric: touchdown_speed_p95_mps
    op: "<="
    threshold: 0.35
    status: met  # 0.332 with the late-foot descent (0.81 before), report of b577d7b; worst 0.282 on seeds 101-103 (4927b17)
    smoke: {profile: quiet, speed: "1.0", sensors.seed: "101"}
  - id: e2-motor-6-db
    source: goal
    claim: "The quiet profile is at least 6 dB(rel) below the default-like profile at every speed on the motor-and-gear noise proxy (issue 16)"
    experiment: e2
    check: difference
    metric: motor_noise_proxy_db
    group_by: [speed, sensors.seed]
    a: {profile: quiet}
    b: {profile: default-like}
    op: "<="
    threshold: -6
    status: open
  # ---- E3 turning on a slippery floor (mu 0.15)
  - id: e3-nmpc-above-3-radps
    source: paper
    claim: "The NMPC turns faster than 3.0 rad/s on the slippery floor (held for 1 s)"
    experiment: e3
    where: {controller: nmpc}
    check: all
    metric: max_yaw_rate_held_1s_radps
    op: ">"
    threshold: 3.0
    status: met
    smoke: {controller: nmpc}
  - id: e3-nmpc-turns-1-radps-faster-than-cmpc-fixed
    source: paper
    claim: "The NMPC holds a yaw rate at least 1 rad/s higher than the fixed-rate convex MPC before it falls"
    experiment: e3
    check: difference
    metric: max_yaw_rate_held_1s_radps
    a: {controller: nmpc}
    b: {controller: cmpc-fixed}
    op: ">="
    threshold: 1.0
    status: met
  # ---- E4 challenging terrain, walking blind, 20 evaluation seeds each
  - id: e4-nmpc-blocks
    source: paper
    claim: "The NMPC crosses the scattered wooden blocks in every trial"
    experiment: e4
    where: {controller: nmpc, terrain.type: blocks}
    check: count
    metric: fell
    op: "=="
    threshold: 0
    at_least: 1.0
    status: met
    smoke: {controller: nmpc, terrain.type: blocks, terrain.seed: "101"}
  - id: e4-nmpc-boxes
    source: paper
    claim: "The NMPC crosses the pile of light cardboard boxes in every trial"
    experiment: e4
    where: {controller: nmpc, terrain.type: boxes}
    check: count
    metric: fell
    op: "=="
    threshold: 0
    at_least: 1.0
    status: open
  - id: e4-nmpc-boxes-camera
    source: goal
    claim: "With the depth camera on during flat walking, the NMPC crosses the boxes in at least 90 % of the trials (issue 15)"
    experiment: e4-camera
    where: {terrain.type: boxes}
    check: count
    metric: fell
    op: "=="
    threshold: 0
    at_least: 0.9
    # 6 of 20 in the report of dae328c (4 of 20 blind; blocks 19 of 20 with the camera, 20 of 20 blind)
    status: open
  - id: e3-nmpc-untold-3.5-radps
    source: goal
    claim: "Not told the floor's friction, the NMPC holds at least 3.5 rad/s on the mu 0.15 floor"
    experiment: e3
    where: {controller: nmpc, friction: untold}
    check: all
    metric: max_yaw_rate_held_1s_radps
    op: ">="
    threshold: 3.5
    status: met  # 4.91 rad/s, report of 163c672
    smoke: {controller: nmpc, friction: untold}
  - id: e4-low-friction-nmpc-straight
    source: goal
    claim: "On an unannounced mu 0.3 floor the NMPC walks straight at 0.6-1.2 m/s without falling"
    experiment: e4-low-friction
    where: {controller: nmpc, command.yaw_rate: "0.0"}
    check: all
    metric: fell
    op: "=="
    threshold: 0
    # 8 of 8 in the report of 163c672; 7 of 8 with the late-foot descent of 65e9ad4 (1.2 m/s, seed
    # 101 fell); 8 of 8 again with the NMPC's slip weights (report of bc6442d)
    status: met
    smoke: {controller: nmpc, command.vx: "1.2", command.yaw_rate: "0.0", sensors.seed: "101"}
  - id: e4-low-friction-nmpc-turning
    source: goal
    claim: "On an unannounced mu 0.3 floor the NMPC walks at 0.6-1.2 m/s turning at +-1 rad/s without falling"
    experiment: e4-low-friction
    where: {controller: nmpc}
    check: count
    metric: fell
    op: "=="
    threshold: 0
    at_least: 1.0
    # 13 of 24 in the report of b577d7b (0 of 8 turning at 1.0-1.2 m/s); 24 of 24 with the NMPC's
    # slip weights (report of bc6442d)
    status: met
    smoke: {controller: nmpc, command.vx: "1.0", command.yaw_rate: "1.0", sensors.seed: "101"}
  - id: e4-nmpc-slippery
    source: paper
    claim: "The NMPC crosses an unannounced slippery plate (mu 0.1) in every trial (20 evaluation seeds)"
    experiment: e4
    where: {controller: nmpc, terrain.type: slippery}
    check: count
    metric: fell
    op: "=="
    threshold: 0
    at_least: 1.0
    # 20 of 20 with slip handling (0 of 20 before), report of 163c672; 19 of 20 with the late-foot
    # descent (seed 105 fell; report of b577d7b); 20 of 20 with the NMPC's slip weights (bc6442d)
    status: met
    smoke: {controller: nmpc, terrain.type: slippery, terrain.seed: "101"}
  # ---- E5 stairs
  - id: e5-stairs-quieter-than-default
    source: paper
    claim: "On the stairs the stair profile is at least 5 dB(rel) quieter than the fast-stepping default-like profile"
    experiment: e5-stairs
    check: difference
    metric: impact_noise_proxy_db
    a: {profile: stairs}
    b: {profile: default-like}
    op: "<="
    threshold: -5
    status: met
  - id: e5-course-95-percent
    source: goal
    claim: "The guide-dog course (both pauses, up, down, no fall) is completed in at least 95 % of the evaluation seeds"
    experiment: e5-course
    check: count
    metric: course_completed
    op: "=="
    threshold: 1
    at_least: 0.95
    status: met
    smoke: {seed: "101"}
  - id: e5-course-no-stubbed-toe
    source: guard
    claim: "On the course no foot's first contact is on a riser (a stubbed toe; without the footstep planner's level lock seeds 108 and 118 have them)"
    experiment: e5-course
    check: all
    metric: side_touchdowns
    op: "=="
    threshold: 0
    status: met
    smoke: {seed: "108"}
  - id: e5-variants-all
    source: goal
    claim: "The course is completed with every stair variant (rise 10-15 cm, tread 30-60 cm)"
    experiment: e5-variants
    check: count
    metric: course_completed
    op: "=="
    threshold: 1
    at_least: 1.0
    status: met  # 27 of 27 (9 variants x 3 sensor seeds), reports of 3655f99 and 163c672
