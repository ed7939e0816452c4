# Convex-MPC baseline profile (the embedded defaults of `quietstep run`).
# Every key is optional: a file overrides only what it names. Units are SI.
# `quietstep run --config FILE --echo-config` prints the effective values.
control_dt: 0.002          # s, the 500 Hz control tick
body_height: 0.30          # m, trunk origin above the ground
min_stand_time: 0.5        # s standing before walking may start

gait:
  type: trot               # trot | walk | stand
  swing_time: 0.25         # s
  stance_time: 0.25        # s

swing:
  apex_height: 0.08        # m above the higher of lift-off and touchdown
  lift_fraction: 0.35      # 35 % of the swing rising, 65 % descending (the paper)

foothold:
  capture_gain_scale: 1.0  # times sqrt(h/g)
  max_offset: 0.25         # m, clamp of the Raibert + capture-point offset
  lateral_offset: 0.0      # m, extra outward offset of the nominal foothold

contact_detection:         # a swing foot meeting the ground early becomes a stance foot
  enabled: true
  force_threshold: 20      # N of measured foot force
  min_swing_progress: 0.5  # only in the second half of the swing

mpc:
  horizon: 20              # steps
  dt: 0.025                # s per step; the MPC runs once per step (fixed rate)
  friction_coefficient: 0.4
  max_normal_force: 150    # N per foot
  weights:                 # Cheetah's (Di Carlo et al. 2018)
    orientation: [0.25, 0.25, 10]      # roll, pitch, yaw
    position: [2, 2, 50]
    angular_velocity: [0, 0, 0.3]
    velocity: [0.2, 0.2, 0.1]
  force_weight: 4.0e-5     # alpha
  latency: 0.0             # s before a solution may be used (lock-step latency model)

wbic:
  kp_body: [100, 100, 100]
  kd_body: [10, 10, 10]
  kp_orientation: [100, 100, 100]
  kd_orientation: [10, 10, 10]
  kp_foot: [500, 500, 500]
  kd_foot: [10, 10, 10]
  floating_base_weight: 0.1
  reaction_force_weight: 1.0
  friction_coefficient: 0.4
  max_normal_force: 300    # N

stance_gains: {kp: [10, 10, 10], kd: [1, 1, 1]}   # joint PD around the WBC's q_des, qd_des
swing_gains: {kp: [10, 10, 10], kd: [1, 1, 1]}

stand_up:
  duration: 1.5            # s
  kp: 60
  kd: 3
  stand_pose: [0.0, 0.8, -1.6]   # hip, thigh, calf (rad)

safety:
  max_roll: 0.7            # rad
  max_pitch: 0.7           # rad
  min_height: 0.12         # m
  max_wbc_failures: 5      # ticks holding the last command before damping
  damping_kd: 2.0
  max_rejected_samples: 10 # consecutive rejected sensor samples (20 ms) before damping
  # Command guard (control/command_guard.h).
  power_limit: 800.0       # W, sum |tau_est qd| (PowerProtect: trips after 6 net samples over it; SDK range 100-1000)
  comm_timeout: 0.02       # s without a valid robot state (hardware) before damping
  max_foot_height_spread: 0.25  # m between the highest and lowest planned-stance foot
  # Start-up check: the stand-up waits for start_samples sane samples in a row while passive.
  start_samples: 50        # 0.1 s
  start_max_tilt: 0.35     # rad from level (upright or lying on its belly)
  start_joint_margin: 0.1  # rad beyond the SDK joint limits
  start_max_gyro: 0.5      # rad/s, the trunk must be still
  start_accel_tolerance: 2.0  # m/s^2 between |IMU specific force| and g

# The linear Kalman filter (estimation/linear_kalman_filter.h); noises after legged_control's Go1.
kalman:
  imu_process_noise_position: 0.02
  imu_process_noise_velocity: 0.02
  foot_process_noise_position: 0.002
  foot_sensor_noise_position: 0.005
  foot_sensor_noise_velocity: 0.1
  foot_height_sensor_noise: 0.01
  foot_radius: 0.02            # m
  rolling_feet: true           # the foot sphere rolls: its centre moves with the calf's rotation
  contact_force_threshold: 20.0  # N, full contact trust at or above
  stance_ramp_fraction: 0.2    # trust ramps over the first and last 20 % of scheduled stance
  measured_contact_trust: 0.5  # a loaded foot the schedule does not vouch for
  low_trust_noise_gain: 100.0  # noise x (1 + gain (1 - trust))

# Screening of every sensor sample (estimation/sensor_check.h); a rejected sample is
# counted and the last estimate held.
sensor_check:
  max_gyro: 34.9           # rad/s, IMU range
  max_accel: 156.9         # m/s^2, IMU range (16 g)
  quaternion_norm_tolerance: 0.05
  joint_limit_margin: 0.2  # rad beyond the model's joint limits
  max_joint_speed: 60.0    # rad/s
  max_foot_force: 2000.0   # N
  frozen_imu_samples: 25   # identical IMU readings in a row

command_limits:
  max_vx: 2.0              # m/s
  max_vy: 0.6              # m/s
  max_yaw_rate: 3.0        # rad/s
  max_accel: 0.5           # m/s^2
  max_yaw_accel: 3.0       # rad/s^2
