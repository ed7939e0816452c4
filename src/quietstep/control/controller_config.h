#pragma once
// Every tuning number of the locomotion controller, with the defaults embedded
// here (the convex-MPC baseline on flat ground). `config/cmpc.yaml` lists the same
// values; a YAML file may override any subset. Loading validates ranges and rejects
// unknown keys; echo() prints the effective configuration.
#include <string>

#include "quietstep/behavior/velocity_command.h"
#include "quietstep/common/types.h"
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
