# quietstep controller profile: every key with its unit and range (quietstep run --echo-config).
# A profile names only the keys it changes; the rest keep these values.
control_dt: 0.002                       # s, the control tick [0.001, 0.01]
body_height: 0.3                        # m, trunk origin above the ground when walking [0.15, 0.4]
friction_coefficient: 0.4               # of the ground, as the MPC and the WBIC assume it until a foot slips [0.05, 2]
min_stand_time: 0.5                     # s standing before walking may start [0, 10]
gait:                                   # the walking gait
  type: trot                            # the foot sequence (trot | walk | stand)
  swing_time: 0.25                      # s a foot is in the air [0.05, 1]
  stance_time: 0.25                     # s a foot is down (trot) [0.05, 2]
swing:                                  # swing-foot trajectories (planning/swing_trajectory.h)
  apex_height: 0.08                     # m above the higher of lift-off, touchdown and the terrain between [0.01, 0.25]
  lift_fraction: 0.35                   # share of the swing rising (the paper: 35 % up, 65 % down) [0.1, 0.9]
  step_up_delay: 0                      # share of the swing x, y wait on a step up (< lift_fraction) [0, 0.5]
  landing_speed: 0                      # m/s down over the last landing_height of the descent; 0: the descent ends at rest [0, 1]
  landing_height: 0.01                  # m above the touchdown the landing at landing_speed starts (at most half the descent's time) [0.001, 0.05]
  landing_depth: 0                      # m below the touchdown the landing reaches at the scheduled touchdown (a lagging foot still lands on time) [0, 0.03]
foothold:                               # Raibert + capture-point footholds (planning/foothold_planner.h)
  capture_gain_scale: 1                 # times sqrt(h/g), the capture-point gain [0, 3]
  max_offset: 0.25                      # m, clamp of the whole offset from the hip (Raibert, capture point, turn, external force) [0.01, 0.5]
  lateral_offset: 0                     # m, extra outward offset of the nominal foothold [-0.05, 0.1]
  external_force_gain: 0                # share of the offset that holds the estimated external force without a moment (0: off; needs disturbance_observer.enabled) [0, 1.5]
  max_external_offset: 0.1              # m, clamp of that offset [0.001, 0.2]
  external_force_dead_band: 0           # N, taken off the horizontal force's magnitude before the offset (the estimate's bias) [0, 50]
contact_detection:                      # early touchdown from the measured foot force
  enabled: true                         # a swing foot meeting the ground late in its swing becomes a stance foot at once (off: also no late descent and no stumble reflex)
  force_threshold: 20                   # N of measured foot force [1, 200]
  min_swing_progress: 0.5               # share of the swing after which a contact counts [0, 1]
  late_descent_speed: 0                 # m/s, a foot without ground at its touchdown keeps descending (0: off) [0, 2]
  late_max_depth: 0.05                  # m below the planned touchdown a late foot descends to [0, 0.2]
  late_max_time: 0.08                   # s after its scheduled touchdown a late foot is a stance foot anyway [0, 0.5]
  stumble_lift: 0                       # m, a swing foot meeting something early in its swing lifts this far above it and retries (0: off) [0, 0.2]
  stumble_max_retries: 2                # retries per swing [0, 10]
mpc:                                    # shared by every MPC strategy
  horizon: 20                           # steps [1, 100]
  dt: 0.025                             # s per step; the fixed-rate MPC runs once per step [0.002, 0.1]
  max_normal_force: 150                 # N per stance foot [10, 1000]
  latency: 0                            # s before a lock-step solution may be used [0, 0.1]
  latency_model: fixed                  # lock-step latency: the fixed one, or the measured compute time (not deterministic) (fixed | measured)
cmpc:                                   # the convex MPC (cmpc-fixed, cmpc-fast)
  weights:                              # of the state error (Cheetah's order)
    orientation: [0.25, 0.25, 10]       # roll, pitch, yaw [0, 1e+06] each
    position: [2, 2, 50]                # COM x, y, z [0, 1e+06] each
    angular_velocity: [0, 0, 0.3]       # world frame [0, 1e+06] each
    velocity: [0.2, 0.2, 0.1]           # COM, world frame [0, 1e+06] each
  force_weight: 4e-05                   # alpha, on every force component [1e-09, 1]
nmpc:                                   # the SO(3) NMPC
  weights:                              # of the cost (the paper's form)
    position: [20, 20, 200]             # COM x, y, z [0, 1e+06] each
    velocity: [5, 5, 10]                # COM, world frame [0, 1e+06] each
    angular_velocity: [1, 1, 1]         # body frame [0, 1e+06] each
    orientation: [300, 300, 100]        # roll, pitch, yaw components of the SO(3) error [0, 1e+06] each
    force: [1e-04, 1e-04, 1e-04]        # per foot, x, y, z, from the weight-sharing reference [1e-09, 1] each
  slip_weights:                         # of the cost on slippery ground (friction estimate below slippery_share of the assumed)
    position: [20, 20, 200]             # COM x, y, z [0, 1e+06] each
    velocity: [5, 5, 10]                # COM, world frame [0, 1e+06] each
    angular_velocity: [0.4, 0.4, 9]     # body frame [0, 1e+06] each
    orientation: [10, 10, 300]          # roll, pitch, yaw components of the SO(3) error [0, 1e+06] each
    force: [1e-04, 1e-04, 1e-04]        # per foot, x, y, z, from the weight-sharing reference [1e-09, 1] each
  sqp_iterations: 1                     # SQP iterations per update (1: real-time iteration) [1, 20]
  exact_exponential: false              # orientation update by the exact exponential (else 3rd order)
wbic:                                   # whole-body impulse control (wbc/wbic.h)
  body:                                 # trunk position task
    kp: [100, 100, 100]                 # 1/s^2, per axis [0, 5000] each
    kd: [10, 10, 10]                    # 1/s, per axis [0, 500] each
  orientation:                          # trunk orientation task
    kp: [100, 100, 100]                 # 1/s^2, per axis [0, 5000] each
    kd: [10, 10, 10]                    # 1/s, per axis [0, 500] each
  foot:                                 # swing-foot position tasks
    kp: [500, 500, 500]                 # 1/s^2, per axis [0, 5000] each
    kd: [10, 10, 10]                    # 1/s, per axis [0, 500] each
  floating_base_weight: 0.1             # Q1 on the floating-base relaxation [1e-06, 1e+06]
  reaction_force_weight: 1              # Q2 on the reaction-force relaxation [1e-06, 1e+06]
  max_normal_force: 300                 # N per stance foot [10, 2000]
  pinv_tolerance: 1e-06                 # relative singular-value cut-off of the pseudo-inverses [1e-12, 0.01]
stance_gains:                           # joint PD around the WBC's q_des, qd_des, stance legs
  kp: [10, 10, 10]                      # N m/rad, hip, thigh, calf [0, 500] each
  kd: [1, 1, 1]                         # N m s/rad, hip, thigh, calf [0, 50] each
swing_gains:                            # swing legs
  kp: [10, 10, 10]                      # N m/rad, hip, thigh, calf [0, 500] each
  kd: [1, 1, 1]                         # N m s/rad, hip, thigh, calf [0, 50] each
slip_stance_gains:                      # stance legs for a moment after a slip (friction_estimate.recovery_gains_time)
  kp: [10, 10, 10]                      # N m/rad, hip, thigh, calf [0, 500] each
  kd: [2, 2, 2]                         # N m s/rad, hip, thigh, calf [0, 50] each
terrain:                                # perception and stairs
  perception: false                     # fuse depth frames into an elevation map: footholds, clearance, body height
  stair_guide: false                    # the guide-dog stair behaviour (needs perception)
  map:                                  # the elevation map (perception/elevation_map.h)
    resolution: 0.02                    # m per cell [0.005, 0.2]
    length: 3                           # m, side of the robot-centric grid (a whole number of cells) [0.5, 10]
    min_variance: 9e-06                 # m^2, floor of a cell's height variance [1e-12, 1]
    max_variance: 0.01                  # m^2, a cell this uncertain counts as unknown [1e-09, 10]
    mahalanobis_threshold: 2.5          # a measurement further off is an outlier [0.1, 100]
    multi_height_noise: 9e-07           # m^2 added to an old cell that disagrees [0, 1]
    motion_noise_per_m: 1e-04           # m^2 of height variance per metre travelled [0, 1]
    normal_radius: 0.05                 # m, neighbourhood of a cell's surface normal [0.005, 0.5]
    max_slope: 0.35                     # rad, steepest steppable surface [0.01, 1.5]
    max_roughness: 0.01                 # m RMS from the local plane, roughest steppable surface [1e-04, 0.2]
    edge_height: 0.03                   # m, a neighbour this much higher or lower makes an edge [0.005, 0.5]
    min_edge_distance: 0.05             # m, landings at least this far from an edge [0, 0.1]
    max_edge_distance: 0.1              # m, edge distances are computed up to this [0.005, 0.5]
    min_normal_support: 0.5             # share of the normal's disc that must be known [0.01, 1]
  foothold_search:                      # steppable footholds (perception/foothold_search.h)
    search_radius: 0.1                  # m around the nominal foothold [0.01, 0.3]
    distance_weight: 1                  # cost per m moved from the nominal [0, 100]
    slope_weight: 0.05                  # cost (m) per rad of slope [0, 100]
    edge_weight: 1.5                    # cost per m inside the edge clearance [0, 100]
    edge_clearance: 0.08                # m, edges closer than this cost (<= map.max_edge_distance) [0, 0.5]
    height_weight: 0                    # cost per m above the lowest steppable cell nearby (flat walking among loose objects; 0 on stairs) [0, 100]
  guide:                                # the stair behaviour (behavior/stair_guide.h)
    approach_distance: 1                # m from the front feet: slow down when a step is this close [0.2, 3]
    approach_speed: 0.35                # m/s while approaching the first step [0.05, 1]
    step_on_distance: 0.45              # m from the front feet: stop, then step on [0.05, 1]
    climb_speed: 0.35                   # m/s on the stairs [0.05, 1]
    descend_speed: 0.35                 # m/s down the ramp [0.05, 1]
    min_rise: 0.05                      # m above the floor that counts as a step [0.01, 0.2]
    min_drop: 0.03                      # m below the landing that counts as a descent [0.01, 0.2]
    top_stop_distance: 0.45             # m, stop on the landing when a descent is this close [0.05, 2]
    level_tolerance: 0.03               # m, four feet within this stand on one level [0.005, 0.1]
    align_gain: 0.5                     # 1/s, yaw rate per rad of angle to the edge ahead [0, 5]
    align_max_rate: 0.15                # rad/s [0.01, 1]
  stair_gait:                           # the gait on the stairs (trot or walk)
    type: walk                          # the foot sequence (trot | walk | stand)
    swing_time: 0.25                    # s a foot is in the air [0.05, 1]
    stance_time: 0.75                   # s a foot is down (trot) [0.05, 2]
  stair_min_normal_force: 10            # N per stance foot in the MPC on the stairs [0, 30]
  stair_stance_gains:                   # joint gains of stance legs on the stairs
    kp: [10, 10, 10]                    # N m/rad, hip, thigh, calf [0, 500] each
    kd: [2, 1, 1]                       # N m s/rad, hip, thigh, calf [0, 50] each
  stair_swing_gains:                    # joint gains of swing legs on the stairs
    kp: [10, 10, 10]                    # N m/rad, hip, thigh, calf [0, 500] each
    kd: [2, 1, 1]                       # N m s/rad, hip, thigh, calf [0, 50] each
stand_up:                               # from lying to standing
  duration: 1.5                         # s [0.2, 10]
  kp: 60                                # N m/rad, joint stiffness while standing up [1, 500]
  kd: 3                                 # N m s/rad [0, 50]
  stand_pose: [0, 0.8, -1.6]            # rad, hip, thigh, calf at the end [-3, 3] each
safety:                                 # the safety monitor and the command guard
  max_roll: 0.7                         # rad [0.1, 1.5]
  max_pitch: 0.7                        # rad [0.1, 1.5]
  min_height: 0.12                      # m, trunk origin above the lowest foot [0, 0.3]
  max_wbc_failures: 5                   # ticks holding the last command before damping [0, 100]
  damping_kd: 2                         # N m s/rad, joint damping of the safe mode [0.1, 20]
  max_rejected_samples: 10              # consecutive rejected sensor samples before damping [0, 500]
  power_limit: 800                      # W, sum |tau qd| (trips after 6 net samples over it) [10, 2000]
  comm_timeout: 0.02                    # s without a valid robot state (hardware) before damping [0.002, 1]
  max_foot_height_spread: 0.25          # m between the highest and lowest stance foot [0.02, 1]
  start_samples: 50                     # sane samples in a row before the stand-up may start [1, 5000]
  start_max_tilt: 0.35                  # rad from level (upright or on its belly) [0.02, 1.5]
  start_joint_margin: 0.1               # rad beyond the SDK joint limits [0, 0.5]
  start_max_gyro: 0.5                   # rad/s, the trunk must be still [0.01, 10]
  start_accel_tolerance: 2              # m/s^2 between |IMU specific force| and g [0.1, 9]
sensor_check:                           # screening of every sensor sample
  max_gyro: 34.9                        # rad/s, the IMU's range [1, 100]
  max_accel: 156.9                      # m/s^2, the IMU's range (16 g) [10, 1000]
  quaternion_norm_tolerance: 0.05       # allowed | |q| - 1 | [1e-06, 0.5]
  joint_limit_margin: 0.2               # rad beyond the model's joint limits [0, 1]
  max_joint_speed: 60                   # rad/s [1, 200]
  max_foot_force: 2000                  # N [1, 1e+05]
  frozen_imu_samples: 25                # identical IMU readings in a row [2, 10000]
kalman:                                 # the linear Kalman filter (estimation/linear_kalman_filter.h)
  imu_process_noise_position: 0.02      # s_p: Q_p = s_p dt / 20 [1e-09, 100]
  imu_process_noise_velocity: 0.02      # s_v: Q_v = s_v 9.81 dt / 20 [1e-09, 100]
  foot_process_noise_position: 0.002    # s_foot: Q_foot = s_foot dt [1e-09, 100]
  foot_sensor_noise_position: 0.005     # m^2, foot - base position [1e-09, 100]
  foot_sensor_noise_velocity: 0.1       # (m/s)^2, base velocity from a foot [1e-09, 100]
  foot_height_sensor_noise: 0.01        # m^2, foot height over the ground [1e-09, 100]
  rolling_feet: true                    # the foot sphere rolls: its centre moves with the calf's rotation
  contact_force_threshold: 20           # N, full contact trust at or above [0.1, 500]
  stance_ramp_fraction: 0.2             # trust ramps over this share at both ends of stance [0.01, 0.5]
  measured_contact_trust: 0.5           # of a loaded foot the schedule does not vouch for [0, 1]
  low_trust_noise_gain: 100             # noise x (1 + gain (1 - trust)) [0, 1e+06]
slip:                                   # slip detection on the stance feet (estimation/slip_detector.h)
  speed_threshold: 0.3                  # m/s, horizontal speed of a loaded stance foot [0.05, 2]
  relative_speed_threshold: 0.4         # m/s, between two stance feet [0.05, 2]
  force_threshold: 25                   # N of measured force: a loaded foot [1, 200]
  min_stance_progress: 0.15             # share of the stance before a slip counts [0, 1]
  max_stance_progress: 0.85             # share of the stance after which it no longer counts [0, 1]
  confirm_ticks: 3                      # consecutive ticks above a threshold [1, 50]
friction_estimate:                      # friction coefficient lowered after slips (estimation/friction_estimator.h)
  enabled: true                         # lower the friction coefficient of the MPC and the WBIC when a foot slips
  margin: 0.8                           # estimate after a slip, as a share of the slip's force ratio [0.1, 1]
  min_coefficient: 0.05                 # the estimate never goes below [0.02, 1]
  hold_time: 2                          # s without a slip before the estimate recovers [0, 60]
  recovery_rate: 0.05                   # per s, towards the profile's friction_coefficient [0, 10]
  recovery_gains_time: 0.5              # s after a slip with the slip gains on stance legs [0, 60]
  slippery_share: 0.75                  # the estimate below this share of friction_coefficient: slippery ground (the NMPC's slip weights) [0, 1]
disturbance_observer:                   # external force on the trunk (estimation/disturbance_observer.h)
  enabled: false                        # estimate the external force on the trunk
  plan_with_force: true                 # the MPC and the WBIC plan with the estimate (false: only foothold.external_force_gain uses it)
  bandwidth: 2                          # 1/s, how fast the estimate follows the force [0.1, 50]
  max_force: 60                         # N, the estimate's magnitude is clamped here [0, 500]
command_limits:                         # the operator's velocity command
  max_vx: 2                             # m/s, |forward| [0, 4]
  max_vy: 0.6                           # m/s, |lateral| [0, 2]
  max_yaw_rate: 3                       # rad/s [0, 6]
  max_accel: 0.5                        # m/s^2 on vx and vy (the handler feels it) [0.05, 10]
  max_yaw_accel: 3                      # rad/s^2 [0.05, 20]
