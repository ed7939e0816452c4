#include "quietstep/control/controller_config.h"

#include "quietstep/common/config_reader.h"
#include "quietstep/common/settings_yaml.h"

namespace quietstep::control {

void describe(SettingsVisitor& v, JointGains& s) {
  v.field("kp", s.kp, {0.0, 500.0}, "N m/rad, hip, thigh, calf");
  v.field("kd", s.kd, {0.0, 50.0}, "N m s/rad, hip, thigh, calf");
}

void describe(SettingsVisitor& v, TerrainSettings& s) {
  v.field("perception", s.perception, "fuse depth frames into an elevation map: footholds, clearance, body height");
  v.field("stair_guide", s.stair_guide, "the guide-dog stair behaviour (needs perception)");
  group(v, "map", s.map, "the elevation map (perception/elevation_map.h)");
  group(v, "foothold_search", s.foothold_search, "steppable footholds (perception/foothold_search.h)");
  group(v, "guide", s.guide, "the stair behaviour (behavior/stair_guide.h)");
  group(v, "stair_gait", s.stair_gait, "the gait on the stairs (trot or walk)");
  v.field("stair_min_normal_force", s.stair_min_normal_force, {0.0, 30.0},
          "N per stance foot in the MPC on the stairs");
  group(v, "stair_stance_gains", s.stair_stance_gains, "joint gains of stance legs on the stairs");
  group(v, "stair_swing_gains", s.stair_swing_gains, "joint gains of swing legs on the stairs");
}

void describe(SettingsVisitor& v, ControllerConfig& c) {
  v.field("control_dt", c.control_dt, {0.001, 0.01}, "s, the control tick");
  v.field("body_height", c.body_height, {0.15, 0.40}, "m, trunk origin above the ground when walking");
  v.field("friction_coefficient", c.friction_coefficient, {0.05, 2.0},
          "of the ground, as the MPC and the WBIC assume it until a foot slips");
  describe(v, c.behavior);
  group(v, "gait", c.gait, "the walking gait");
  group(v, "swing", c.swing, "swing-foot trajectories (planning/swing_trajectory.h)");
  group(v, "foothold", c.foothold, "Raibert + capture-point footholds (planning/foothold_planner.h)");
  group(v, "contact_detection", c.contact_detection, "early touchdown from the measured foot force");
  group(v, "mpc", c.mpc, "shared by every MPC strategy");
  group(v, "cmpc", c.cmpc, "the convex MPC (cmpc-fixed, cmpc-fast)");
  group(v, "nmpc", c.nmpc, "the SO(3) NMPC");
  group(v, "wbic", c.wbic, "whole-body impulse control (wbc/wbic.h)");
  group(v, "stance_gains", c.stance_gains, "joint PD around the WBC's q_des, qd_des, stance legs");
  group(v, "swing_gains", c.swing_gains, "swing legs");
  group(v, "slip_stance_gains", c.slip_stance_gains, "stance legs for a moment after a slip (friction_estimate.recovery_gains_time)");
  group(v, "terrain", c.terrain, "perception and stairs");
  group(v, "stand_up", c.stand_up, "from lying to standing");
  group(v, "safety", c.safety, "the safety monitor and the command guard");
  group(v, "sensor_check", c.sensor_check, "screening of every sensor sample");
  group(v, "kalman", c.kalman, "the linear Kalman filter (estimation/linear_kalman_filter.h)");
  group(v, "slip", c.slip, "slip detection on the stance feet (estimation/slip_detector.h)");
  group(v, "friction_estimate", c.friction_estimate, "friction coefficient lowered after slips (estimation/friction_estimator.h)");
  group(v, "disturbance_observer", c.disturbance_observer, "external force on the trunk (estimation/disturbance_observer.h)");
  group(v, "command_limits", c.command_limits, "the operator's velocity command");
}

namespace {

ControllerConfig fromNode(const YAML::Node& node, ControllerConfig c = {}) {
  readSettings(node, c);
  validate(c);
  return c;
}

}  // namespace

void validate(const ControllerConfig& c) {
  checkSettings(c);
  if (c.mpc.dt < c.control_dt) throw ConfigError("config: mpc.dt must not be shorter than control_dt");
  if (c.mpc.horizon * c.mpc.dt < c.gait.swing_time)
    throw ConfigError("config: the MPC horizon (mpc.horizon * mpc.dt) must cover at least one swing (gait.swing_time)");
  if (c.stand_up.stand_pose[2] > -0.888 || c.stand_up.stand_pose[2] < -2.721)
    throw ConfigError("config: stand_up.stand_pose calf angle must be within the joint limits [-2.721, -0.888]");
  if (c.swing.step_up_delay >= c.swing.lift_fraction)
    throw ConfigError("config: swing.step_up_delay must be shorter than swing.lift_fraction");
  if (c.terrain.stair_guide && !c.terrain.perception)
    throw ConfigError("config: terrain.stair_guide needs terrain.perception (the guide reads the map)");
  if (c.slip.min_stance_progress >= c.slip.max_stance_progress)
    throw ConfigError("config: slip.min_stance_progress must be below slip.max_stance_progress");
  if (c.terrain.stair_gait.type == "stand")
    throw ConfigError("config: terrain.stair_gait.type must be trot or walk (a stair gait moves)");
}

ControllerConfig loadControllerConfig(const std::string& yaml_path) { return fromNode(loadYamlFile(yaml_path)); }

ControllerConfig controllerConfigFromYaml(const std::string& yaml_text, const ControllerConfig& base) {
  try {
    return fromNode(YAML::Load(yaml_text), base);
  } catch (const YAML::Exception& e) {
    throw ConfigError(std::string("config: invalid YAML: ") + e.what());
  }
}

std::string echo(const ControllerConfig& c) {
  return "# quietstep controller profile: every key with its unit and range (quietstep run --echo-config).\n"
         "# A profile names only the keys it changes; the rest keep these values.\n" +
         echoSettings(c);
}

}  // namespace quietstep::control
