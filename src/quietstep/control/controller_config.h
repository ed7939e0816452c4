#pragma once
// Every tuning number of the locomotion controller, with the defaults embedded
// here (the convex-MPC baseline on flat ground). `config/cmpc.yaml` lists the same
// values; a YAML file may override any subset. Loading validates ranges and rejects
// unknown keys; echo() prints the effective configuration.
#include <string>

#include "quietstep/behavior/velocity_command.h"
#include "quietstep/common/types.h"
#include "quietstep/behavior/stair_guide.h"
#include "quietstep/estimation/linear_kalman_filter.h"
#include "quietstep/estimation/sensor_check.h"

namespace quietstep::control {

struct GaitConfig {
  std::string type = "trot";  // trot | walk | stand
  double swing_time = 0.25;   // s
  double stance_time = 0.25;  // s (trot)
};

struct SwingConfig {
  double apex_height = 0.08;   // m
  double lift_fraction = 0.35; // share of swing time rising (paper: 35 % up, 65 % down)
  double step_up_delay = 0.0;  // share of swing time x, y wait on a step up (planning/swing_trajectory.h)
};

struct FootholdConfig {
  double capture_gain_scale = 1.0;  // times sqrt(h/g)
  double max_offset = 0.25;         // m
  double lateral_offset = 0.0;      // m, extra outward offset of the nominal foothold
};

// Early touchdown detection from the measured foot force (see FootstepPlanner).
struct ContactDetectionConfig {
  bool enabled = true;
  double force_threshold = 20.0;    // N
  double min_swing_progress = 0.5;  // share of the swing after which a contact counts
};

struct MpcConfig {
  int horizon = 20;
  double dt = 0.025;  // s
  double friction_coefficient = 0.4;
  double max_normal_force = 150.0;  // N
  // roll, pitch, yaw, x, y, z, wx, wy, wz, vx, vy, vz
  Eigen::Matrix<double, 12, 1> weights =
      (Eigen::Matrix<double, 12, 1>() << 0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1).finished();
  double force_weight = 4e-5;
  double latency = 0.0;                 // s, lock-step latency model
  std::string latency_model = "fixed";  // fixed | measured (the compute time; not deterministic)
};

// Weights and iterations of the SO(3) NMPC (used with --controller nmpc).
struct NmpcConfig {
  Vec3 position = Vec3(20, 20, 200);
  Vec3 velocity = Vec3(5, 5, 10);
  Vec3 angular_velocity = Vec3(1, 1, 1);
  Vec3 orientation = Vec3(300, 300, 100);
  Vec3 force = Vec3(1e-4, 1e-4, 1e-4);
  int sqp_iterations = 1;
  bool exact_exponential = false;
};

struct WbicConfig {
  Vec3 kp_body = Vec3(100, 100, 100), kd_body = Vec3(10, 10, 10);
  Vec3 kp_orientation = Vec3(100, 100, 100), kd_orientation = Vec3(10, 10, 10);
  Vec3 kp_foot = Vec3(500, 500, 500), kd_foot = Vec3(10, 10, 10);
  double floating_base_weight = 0.1;
  double reaction_force_weight = 1.0;
  double friction_coefficient = 0.4;
  double max_normal_force = 300.0;
};

struct JointGains {
  Vec3 kp = Vec3(10, 10, 10);  // hip, thigh, calf
  Vec3 kd = Vec3(1, 1, 1);
};

// Perception and stairs: the elevation map fed with depth frames (footholds on steppable ground,
// swing clearance, body height and pitch following the terrain) and the guide-dog stair behaviour
// (behavior/stair_guide.h) with the stair joint gains (the paper: Kd 2 / 1 / 1).
struct TerrainConfig {
  bool perception = false;      // fuse depth frames (LocomotionController::addDepthFrame) into a map
  bool stair_guide = false;     // pause at the first step and at the top; needs perception
  double search_radius = 0.10;  // m, foothold search around the nominal foothold
  double min_edge_distance = 0.05;  // m, landings at least this far from a stair edge (foot radius + margin)
  behavior::StairGuideConfig guide;
  // The gait on the stairs and the ramp (climb and descend phases): a four-beat walk keeps three
  // feet down, so the support polygon stays under the body while one foot steps up.
  GaitConfig stair_gait{"walk", 0.25, 0.75};
  // N per stance foot in the MPC on the stairs (mpc/mpc_problem.h): an unloaded front foot near a
  // nosing slid off it when the first rear foot lifted (simulation).
  double stair_min_normal_force = 10.0;
  JointGains stair_stance_gains{Vec3(10, 10, 10), Vec3(2, 1, 1)};
  JointGains stair_swing_gains{Vec3(10, 10, 10), Vec3(2, 1, 1)};
};

struct StandUpConfig {
  double duration = 1.5;  // s
  double kp = 60.0;
  double kd = 3.0;
  Vec3 stand_pose = Vec3(0.0, 0.8, -1.6);  // hip, thigh, calf (rad) at the end of stand-up
};

struct SafetyConfig {
  double max_roll = 0.7;    // rad
  double max_pitch = 0.7;   // rad
  double min_height = 0.12; // m, trunk origin above the ground
  int max_wbc_failures = 5; // consecutive ticks holding the last command before damping
  int max_rejected_samples = 10;  // consecutive rejected sensor samples (20 ms) before damping
  double damping_kd = 2.0;  // joint damping of the safe mode
  // The command guard (control/command_guard.h).
  double power_limit = 800.0;   // W, sum of |tau_est qd| over the joints (Unitree's PowerProtect range: 100..1000)
  double comm_timeout = 0.02;   // s without a valid robot state (hardware loop) before damping
  double max_foot_height_spread = 0.25;  // m between the highest and the lowest planned-stance foot
  // Start-up check: the stand-up waits for this many consecutive sane samples while passive.
  int start_samples = 50;             // 0.1 s at 500 Hz
  double start_max_tilt = 0.35;       // rad from level: upright or lying on its belly, not on its side
  double start_joint_margin = 0.1;    // rad allowed beyond the SDK joint limits (go1.md 1.4)
  double start_max_gyro = 0.5;        // rad/s: the trunk must be still
  double start_accel_tolerance = 2.0; // m/s^2 between |IMU specific force| and g: still, and a live IMU
};

struct ControllerConfig {
  double control_dt = 0.002;  // s (500 Hz)
  double body_height = 0.30;  // m, trunk origin above the ground when walking
  GaitConfig gait;
  SwingConfig swing;
  FootholdConfig foothold;
  ContactDetectionConfig contact_detection;
  MpcConfig mpc;
  NmpcConfig nmpc;
  TerrainConfig terrain;
  WbicConfig wbic;
  JointGains stance_gains;
  JointGains swing_gains;
  StandUpConfig stand_up;
  SafetyConfig safety;
  estimation::SensorCheckConfig sensor_check;
  estimation::KalmanFilterConfig kalman;  // the state estimator (estimation/linear_kalman_filter.h)
  behavior::VelocityLimits command_limits;
  double min_stand_time = 0.5;  // s in stand before walking
};

// Loads overrides from a YAML file onto the defaults; throws ConfigError naming the key.
ControllerConfig loadControllerConfig(const std::string& yaml_path);
// Applies the YAML text onto `base` (for tests, embedded profiles and overrides).
ControllerConfig controllerConfigFromYaml(const std::string& yaml_text, const ControllerConfig& base = {});
// Cross-field checks (e.g. swing time a multiple of the control period); throws ConfigError.
void validate(const ControllerConfig& config);
// Human-readable dump of every value.
std::string echo(const ControllerConfig& config);

}  // namespace quietstep::control
