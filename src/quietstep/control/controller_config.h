#pragma once
// Every tuning number of the locomotion controller. Each library owns its settings struct and its
// one description (common/settings.h); ControllerConfig only gathers them under the keys of a
// profile. The defaults embedded in those structs are the convex-MPC baseline on flat ground;
// `config/cmpc.yaml` is their listing (`quietstep run --echo-config` prints it). A YAML profile
// overrides any subset; loading checks ranges and rejects unknown keys, naming the key.
#include <string>

#include "quietstep/behavior/behavior_fsm.h"
#include "quietstep/behavior/stair_guide.h"
#include "quietstep/behavior/velocity_command.h"
#include "quietstep/common/settings.h"
#include "quietstep/control/joint_gains.h"
#include "quietstep/control/stand_up.h"
#include "quietstep/estimation/disturbance_observer.h"
#include "quietstep/estimation/friction_estimator.h"
#include "quietstep/estimation/linear_kalman_filter.h"
#include "quietstep/estimation/slip_detector.h"
#include "quietstep/gait/gait_schedule.h"
#include "quietstep/mpc/convex_mpc.h"
#include "quietstep/mpc/mpc_settings.h"
#include "quietstep/mpc/nmpc.h"
#include "quietstep/perception/elevation_map.h"
#include "quietstep/perception/foothold_search.h"
#include "quietstep/planning/foothold_planner.h"
#include "quietstep/planning/footstep_planner.h"
#include "quietstep/planning/swing_trajectory.h"
#include "quietstep/safety/safety_settings.h"
#include "quietstep/safety/sensor_check.h"
#include "quietstep/wbc/wbic.h"

namespace quietstep::control {

// Perception and stairs: the elevation map fed with depth frames (footholds on steppable ground,
// swing clearance, body height and pitch following the terrain) and the guide-dog stair behaviour
// (behavior/stair_guide.h) with the stair joint gains (the paper: Kd 2 / 1 / 1).
struct TerrainSettings {
  bool perception = false;   // fuse depth frames (LocomotionController::addDepthFrame) into a map
  bool stair_guide = false;  // pause at the first step and at the top; needs perception
  perception::ElevationMapSettings map;
  perception::FootholdSearchSettings foothold_search;
  behavior::StairGuideSettings guide;
  // The gait on the stairs and the ramp (climb and descend phases): a four-beat walk keeps three
  // feet down, so the support polygon stays under the body while one foot steps up.
  gait::GaitSettings stair_gait{"walk", 0.25, 0.75};
  // N per stance foot in the MPC on the stairs (mpc/mpc_problem.h): an unloaded front foot near a
  // nosing slid off it when the first rear foot lifted (simulation).
  double stair_min_normal_force = 10.0;
  JointGains stair_stance_gains{Vec3(10, 10, 10), Vec3(2, 1, 1)};
  JointGains stair_swing_gains{Vec3(10, 10, 10), Vec3(2, 1, 1)};
};
void describe(SettingsVisitor& v, TerrainSettings& s);

struct ControllerConfig {
  double control_dt = 0.002;  // s (500 Hz)
  double body_height = 0.30;  // m, trunk origin above the ground when walking
  // The ground's friction coefficient the controller assumes: the MPC's friction pyramid and the
  // WBIC's. One value for both (the robot's feet have one friction with the ground).
  // An upper bound: after a slip the controller lowers it (friction_estimate, slip).
  double friction_coefficient = 0.4;
  behavior::BehaviorSettings behavior;  // at the root of a profile (min_stand_time)
  gait::GaitSettings gait;
  planning::SwingSettings swing;
  planning::FootholdSettings foothold;
  planning::ContactDetectionSettings contact_detection;
  mpc::MpcSettings mpc;
  mpc::ConvexMpcSettings cmpc;  // cmpc-fixed and cmpc-fast
  mpc::NmpcSettings nmpc;
  wbc::WbicSettings wbic;
  JointGains stance_gains;
  JointGains swing_gains;
  // Stance legs for friction_estimate.recovery_gains_time after a slip (the quiet profile's Kd 0.5
  // lets a sliding foot drag the leg; Kd 2 held the E4 plate 9 of 10 times against 2 of 10).
  JointGains slip_stance_gains{Vec3(10, 10, 10), Vec3(2, 2, 2)};
  TerrainSettings terrain;
  StandUpSettings stand_up;
  safety::SafetySettings safety;
  safety::SensorCheckSettings sensor_check;
  estimation::KalmanFilterSettings kalman;  // the state estimator (estimation/linear_kalman_filter.h)
  estimation::SlipSettings slip;
  estimation::FrictionEstimatorSettings friction_estimate;
  estimation::DisturbanceObserverSettings disturbance_observer;
  behavior::VelocityLimits command_limits;
};
void describe(SettingsVisitor& v, ControllerConfig& c);

// Loads overrides from a YAML file onto the defaults; throws ConfigError naming the key.
ControllerConfig loadControllerConfig(const std::string& yaml_path);
// Applies the YAML text onto `base` (for tests, embedded profiles and overrides).
ControllerConfig controllerConfigFromYaml(const std::string& yaml_text, const ControllerConfig& base = {});
// Every value in its range and the cross-field checks (e.g. the MPC horizon covers a swing);
// throws ConfigError naming the key.
void validate(const ControllerConfig& config);
// Every value as a YAML profile, with units and ranges as comments (config/cmpc.yaml for the defaults).
std::string echo(const ControllerConfig& config);

}  // namespace quietstep::control
