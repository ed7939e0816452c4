#include "quietstep/control/controller_config.h"

#include <cmath>
#include <sstream>

#include "quietstep/common/config_reader.h"

namespace quietstep::control {

namespace {

void readGains(ConfigReader r, JointGains& g) {
  r.read("kp", g.kp, 0.0, 500.0);
  r.read("kd", g.kd, 0.0, 50.0);
  r.rejectUnknownKeys();
}

void readMpc(ConfigReader r, MpcConfig& m) {
  r.read("horizon", m.horizon, 1, 100);
  r.read("dt", m.dt, 0.002, 0.1);
  r.read("friction_coefficient", m.friction_coefficient, 0.05, 2.0);
  r.read("max_normal_force", m.max_normal_force, 10.0, 1000.0);
  if (r.has("weights")) {
    ConfigReader w = r.child("weights");
    Vec3 ori = m.weights.segment<3>(0), pos = m.weights.segment<3>(3), ang = m.weights.segment<3>(6),
         vel = m.weights.segment<3>(9);
    w.read("orientation", ori, 0.0, 1e6);
    w.read("position", pos, 0.0, 1e6);
    w.read("angular_velocity", ang, 0.0, 1e6);
    w.read("velocity", vel, 0.0, 1e6);
    w.rejectUnknownKeys();
    m.weights << ori, pos, ang, vel;
  }
  r.read("force_weight", m.force_weight, 1e-9, 1.0);
  r.read("latency", m.latency, 0.0, 0.1);
  r.read("latency_model", m.latency_model, {"fixed", "measured"});
  r.rejectUnknownKeys();
}

void readNmpc(ConfigReader r, NmpcConfig& n) {
  r.read("position", n.position, 0.0, 1e6);
  r.read("velocity", n.velocity, 0.0, 1e6);
  r.read("angular_velocity", n.angular_velocity, 0.0, 1e6);
  r.read("orientation", n.orientation, 0.0, 1e6);
  r.read("force", n.force, 1e-9, 1.0);
  r.read("sqp_iterations", n.sqp_iterations, 1, 20);
  r.read("exact_exponential", n.exact_exponential);
  r.rejectUnknownKeys();
}

void readWbic(ConfigReader r, WbicConfig& w) {
  r.read("kp_body", w.kp_body, 0.0, 5000.0);
  r.read("kd_body", w.kd_body, 0.0, 500.0);
  r.read("kp_orientation", w.kp_orientation, 0.0, 5000.0);
  r.read("kd_orientation", w.kd_orientation, 0.0, 500.0);
  r.read("kp_foot", w.kp_foot, 0.0, 5000.0);
  r.read("kd_foot", w.kd_foot, 0.0, 500.0);
  r.read("floating_base_weight", w.floating_base_weight, 1e-6, 1e6);
  r.read("reaction_force_weight", w.reaction_force_weight, 1e-6, 1e6);
  r.read("friction_coefficient", w.friction_coefficient, 0.05, 2.0);
  r.read("max_normal_force", w.max_normal_force, 10.0, 2000.0);
  r.rejectUnknownKeys();
}

void readGait(ConfigReader g, GaitConfig& gait, const std::set<std::string>& types) {
  g.read("type", gait.type, types);
  g.read("swing_time", gait.swing_time, 0.05, 1.0);
  g.read("stance_time", gait.stance_time, 0.05, 2.0);
  g.rejectUnknownKeys();
}

void readTerrain(ConfigReader r, TerrainConfig& t) {
  r.read("perception", t.perception);
  r.read("stair_guide", t.stair_guide);
  r.read("search_radius", t.search_radius, 0.01, 0.3);
  r.read("min_edge_distance", t.min_edge_distance, 0.0, 0.1);
  r.read("stair_min_normal_force", t.stair_min_normal_force, 0.0, 30.0);
  {
    ConfigReader g = r.child("guide");
    g.read("approach_distance", t.guide.approach_distance, 0.2, 3.0);
    g.read("approach_speed", t.guide.approach_speed, 0.05, 1.0);
    g.read("step_on_distance", t.guide.step_on_distance, 0.05, 1.0);
    g.read("climb_speed", t.guide.climb_speed, 0.05, 1.0);
    g.read("descend_speed", t.guide.descend_speed, 0.05, 1.0);
    g.read("min_rise", t.guide.min_rise, 0.01, 0.2);
    g.read("min_drop", t.guide.min_drop, 0.01, 0.2);
    g.read("top_stop_distance", t.guide.top_stop_distance, 0.05, 2.0);
    g.read("level_tolerance", t.guide.level_tolerance, 0.005, 0.1);
    g.read("align_gain", t.guide.align_gain, 0.0, 5.0);
    g.read("align_max_rate", t.guide.align_max_rate, 0.01, 1.0);
    g.rejectUnknownKeys();
  }
  readGait(r.child("stair_gait"), t.stair_gait, {"trot", "walk"});
  readGains(r.child("stair_stance_gains"), t.stair_stance_gains);
  readGains(r.child("stair_swing_gains"), t.stair_swing_gains);
  r.rejectUnknownKeys();
}

void readRoot(ConfigReader& r, ControllerConfig& c) {
  r.read("control_dt", c.control_dt, 0.001, 0.01);
  r.read("body_height", c.body_height, 0.15, 0.40);
  r.read("min_stand_time", c.min_stand_time, 0.0, 10.0);
  readGait(r.child("gait"), c.gait, {"trot", "walk", "stand"});
  {
    ConfigReader s = r.child("swing");
    s.read("apex_height", c.swing.apex_height, 0.01, 0.25);
    s.read("lift_fraction", c.swing.lift_fraction, 0.1, 0.9);
    s.read("step_up_delay", c.swing.step_up_delay, 0.0, 0.5);
    s.rejectUnknownKeys();
  }
  {
    ConfigReader f = r.child("foothold");
    f.read("capture_gain_scale", c.foothold.capture_gain_scale, 0.0, 3.0);
    f.read("max_offset", c.foothold.max_offset, 0.01, 0.5);
    f.read("lateral_offset", c.foothold.lateral_offset, -0.05, 0.1);
    f.rejectUnknownKeys();
  }
  {
    ConfigReader d = r.child("contact_detection");
    d.read("enabled", c.contact_detection.enabled);
    d.read("force_threshold", c.contact_detection.force_threshold, 1.0, 200.0);
    d.read("min_swing_progress", c.contact_detection.min_swing_progress, 0.0, 1.0);
    d.rejectUnknownKeys();
  }
  readMpc(r.child("mpc"), c.mpc);
  readNmpc(r.child("nmpc"), c.nmpc);
  readWbic(r.child("wbic"), c.wbic);
  readGains(r.child("stance_gains"), c.stance_gains);
  readGains(r.child("swing_gains"), c.swing_gains);
  readTerrain(r.child("terrain"), c.terrain);
  {
    ConfigReader s = r.child("stand_up");
    s.read("duration", c.stand_up.duration, 0.2, 10.0);
    s.read("kp", c.stand_up.kp, 1.0, 500.0);
    s.read("kd", c.stand_up.kd, 0.0, 50.0);
    s.read("stand_pose", c.stand_up.stand_pose, -3.0, 3.0);
    s.rejectUnknownKeys();
  }
  {
    ConfigReader s = r.child("safety");
    s.read("max_roll", c.safety.max_roll, 0.1, 1.5);
    s.read("max_pitch", c.safety.max_pitch, 0.1, 1.5);
    s.read("min_height", c.safety.min_height, 0.0, 0.3);
    s.read("max_wbc_failures", c.safety.max_wbc_failures, 0, 100);
    s.read("damping_kd", c.safety.damping_kd, 0.1, 20.0);
    s.read("max_rejected_samples", c.safety.max_rejected_samples, 0, 500);
    s.read("power_limit", c.safety.power_limit, 10.0, 2000.0);
    s.read("comm_timeout", c.safety.comm_timeout, 0.002, 1.0);
    s.read("max_foot_height_spread", c.safety.max_foot_height_spread, 0.02, 1.0);
    s.read("start_samples", c.safety.start_samples, 1, 5000);
    s.read("start_max_tilt", c.safety.start_max_tilt, 0.02, 1.5);
    s.read("start_joint_margin", c.safety.start_joint_margin, 0.0, 0.5);
    s.read("start_max_gyro", c.safety.start_max_gyro, 0.01, 10.0);
    s.read("start_accel_tolerance", c.safety.start_accel_tolerance, 0.1, 9.0);
    s.rejectUnknownKeys();
  }
  {
    ConfigReader s = r.child("kalman");
    estimation::KalmanFilterConfig& k = c.kalman;
    s.read("imu_process_noise_position", k.imu_process_noise_position, 1e-9, 100.0);
    s.read("imu_process_noise_velocity", k.imu_process_noise_velocity, 1e-9, 100.0);
    s.read("foot_process_noise_position", k.foot_process_noise_position, 1e-9, 100.0);
    s.read("foot_sensor_noise_position", k.foot_sensor_noise_position, 1e-9, 100.0);
    s.read("foot_sensor_noise_velocity", k.foot_sensor_noise_velocity, 1e-9, 100.0);
    s.read("foot_height_sensor_noise", k.foot_height_sensor_noise, 1e-9, 100.0);
    s.read("foot_radius", k.foot_radius, 0.0, 0.1);
    s.read("rolling_feet", k.rolling_feet);
    s.read("contact_force_threshold", k.contact_force_threshold, 0.1, 500.0);
    s.read("stance_ramp_fraction", k.stance_ramp_fraction, 0.01, 0.5);
    s.read("measured_contact_trust", k.measured_contact_trust, 0.0, 1.0);
    s.read("low_trust_noise_gain", k.low_trust_noise_gain, 0.0, 1e6);
    s.rejectUnknownKeys();
  }
  {
    ConfigReader s = r.child("sensor_check");
    estimation::SensorCheckConfig& k = c.sensor_check;
    s.read("max_gyro", k.max_gyro, 1.0, 100.0);
    s.read("max_accel", k.max_accel, 10.0, 1000.0);
    s.read("quaternion_norm_tolerance", k.quaternion_norm_tolerance, 1e-6, 0.5);
    s.read("joint_limit_margin", k.joint_limit_margin, 0.0, 1.0);
    s.read("max_joint_speed", k.max_joint_speed, 1.0, 200.0);
    s.read("max_foot_force", k.max_foot_force, 1.0, 1e5);
    s.read("frozen_imu_samples", k.frozen_imu_samples, 2, 10000);
    s.rejectUnknownKeys();
  }
  {
    ConfigReader l = r.child("command_limits");
    l.read("max_vx", c.command_limits.max_vx, 0.0, 4.0);
    l.read("max_vy", c.command_limits.max_vy, 0.0, 2.0);
    l.read("max_yaw_rate", c.command_limits.max_yaw_rate, 0.0, 6.0);
    l.read("max_accel", c.command_limits.max_accel, 0.05, 10.0);
    l.read("max_yaw_accel", c.command_limits.max_yaw_accel, 0.05, 20.0);
    l.rejectUnknownKeys();
  }
  r.rejectUnknownKeys();
}

ControllerConfig fromNode(const YAML::Node& node, ControllerConfig c = {}) {
  ConfigReader r(node, "");
  readRoot(r, c);
  validate(c);
  return c;
}

}  // namespace

void validate(const ControllerConfig& c) {
  if (c.mpc.dt < c.control_dt) throw ConfigError("config: mpc.dt must not be shorter than control_dt");
  if (c.mpc.horizon * c.mpc.dt < c.gait.swing_time)
    throw ConfigError("config: the MPC horizon (mpc.horizon * mpc.dt) must cover at least one swing (gait.swing_time)");
  if (c.stand_up.stand_pose[2] > -0.888 || c.stand_up.stand_pose[2] < -2.721)
    throw ConfigError("config: stand_up.stand_pose calf angle must be within the joint limits [-2.721, -0.888]");
  if (c.swing.step_up_delay >= c.swing.lift_fraction)
    throw ConfigError("config: swing.step_up_delay must be shorter than swing.lift_fraction");
  if (c.terrain.stair_guide && !c.terrain.perception)
    throw ConfigError("config: terrain.stair_guide needs terrain.perception (the guide reads the map)");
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
  std::ostringstream s;
  const Eigen::IOFormat row(Eigen::StreamPrecision, Eigen::DontAlignCols, ", ", ", ", "", "", "[", "]");
  s << "control_dt: " << c.control_dt << "\nbody_height: " << c.body_height << "\nmin_stand_time: " << c.min_stand_time
    << "\ngait: {type: " << c.gait.type << ", swing_time: " << c.gait.swing_time
    << ", stance_time: " << c.gait.stance_time << "}\nswing: {apex_height: " << c.swing.apex_height
    << ", lift_fraction: " << c.swing.lift_fraction << ", step_up_delay: " << c.swing.step_up_delay
    << "}\nfoothold: {capture_gain_scale: "
    << c.foothold.capture_gain_scale << ", max_offset: " << c.foothold.max_offset
    << ", lateral_offset: " << c.foothold.lateral_offset << "}\ncontact_detection: {enabled: "
    << (c.contact_detection.enabled ? "true" : "false") << ", force_threshold: " << c.contact_detection.force_threshold
    << ", min_swing_progress: " << c.contact_detection.min_swing_progress << "}\nmpc: {horizon: " << c.mpc.horizon
    << ", dt: " << c.mpc.dt << ", friction_coefficient: " << c.mpc.friction_coefficient
    << ", max_normal_force: " << c.mpc.max_normal_force << ", weights: " << c.mpc.weights.transpose().format(row)
    << ", force_weight: " << c.mpc.force_weight << ", latency: " << c.mpc.latency
    << ", latency_model: " << c.mpc.latency_model << "}\n";
  s << "nmpc: {position: " << c.nmpc.position.transpose().format(row) << ", velocity: "
    << c.nmpc.velocity.transpose().format(row) << ", angular_velocity: "
    << c.nmpc.angular_velocity.transpose().format(row) << ", orientation: "
    << c.nmpc.orientation.transpose().format(row) << ", force: " << c.nmpc.force.transpose().format(row)
    << ", sqp_iterations: " << c.nmpc.sqp_iterations
    << ", exact_exponential: " << (c.nmpc.exact_exponential ? "true" : "false") << "}\n";
  s << "wbic: {kp_body: " << c.wbic.kp_body.transpose().format(row) << ", kd_body: "
    << c.wbic.kd_body.transpose().format(row) << ", kp_orientation: " << c.wbic.kp_orientation.transpose().format(row)
    << ", kd_orientation: " << c.wbic.kd_orientation.transpose().format(row)
    << ", kp_foot: " << c.wbic.kp_foot.transpose().format(row) << ", kd_foot: "
    << c.wbic.kd_foot.transpose().format(row) << ", floating_base_weight: " << c.wbic.floating_base_weight
    << ", reaction_force_weight: " << c.wbic.reaction_force_weight << "}\n";
  s << "stance_gains: {kp: " << c.stance_gains.kp.transpose().format(row)
    << ", kd: " << c.stance_gains.kd.transpose().format(row) << "}\nswing_gains: {kp: "
    << c.swing_gains.kp.transpose().format(row) << ", kd: " << c.swing_gains.kd.transpose().format(row) << "}\n";
  const TerrainConfig& t = c.terrain;
  s << "terrain: {perception: " << (t.perception ? "true" : "false")
    << ", stair_guide: " << (t.stair_guide ? "true" : "false") << ", search_radius: " << t.search_radius << ", min_edge_distance: " << t.min_edge_distance
    << ", stair_min_normal_force: " << t.stair_min_normal_force
    << ", guide: {approach_distance: " << t.guide.approach_distance << ", approach_speed: " << t.guide.approach_speed
    << ", step_on_distance: " << t.guide.step_on_distance
    << ", climb_speed: " << t.guide.climb_speed << ", descend_speed: " << t.guide.descend_speed
    << ", min_rise: " << t.guide.min_rise << ", min_drop: " << t.guide.min_drop
    << ", top_stop_distance: " << t.guide.top_stop_distance << ", level_tolerance: " << t.guide.level_tolerance
    << ", align_gain: " << t.guide.align_gain << ", align_max_rate: " << t.guide.align_max_rate
    << "}, stair_gait: {type: " << t.stair_gait.type << ", swing_time: " << t.stair_gait.swing_time
    << ", stance_time: " << t.stair_gait.stance_time << "}, stair_stance_gains: {kp: " << t.stair_stance_gains.kp.transpose().format(row)
    << ", kd: " << t.stair_stance_gains.kd.transpose().format(row)
    << "}, stair_swing_gains: {kp: " << t.stair_swing_gains.kp.transpose().format(row)
    << ", kd: " << t.stair_swing_gains.kd.transpose().format(row) << "}}\n";
  s << "stand_up: {duration: " << c.stand_up.duration << ", kp: " << c.stand_up.kp << ", kd: " << c.stand_up.kd
    << ", stand_pose: " << c.stand_up.stand_pose.transpose().format(row) << "}\n";
  s << "safety: {max_roll: " << c.safety.max_roll << ", max_pitch: " << c.safety.max_pitch
    << ", min_height: " << c.safety.min_height << ", max_wbc_failures: " << c.safety.max_wbc_failures
    << ", damping_kd: " << c.safety.damping_kd << ", max_rejected_samples: " << c.safety.max_rejected_samples
    << ", power_limit: " << c.safety.power_limit << ", comm_timeout: " << c.safety.comm_timeout
    << ", max_foot_height_spread: " << c.safety.max_foot_height_spread << ", start_samples: " << c.safety.start_samples
    << ", start_max_tilt: " << c.safety.start_max_tilt << ", start_joint_margin: " << c.safety.start_joint_margin
    << ", start_max_gyro: " << c.safety.start_max_gyro << ", start_accel_tolerance: " << c.safety.start_accel_tolerance
    << "}\n";
  const estimation::KalmanFilterConfig& f = c.kalman;
  s << "kalman: {imu_process_noise_position: " << f.imu_process_noise_position
    << ", imu_process_noise_velocity: " << f.imu_process_noise_velocity
    << ", foot_process_noise_position: " << f.foot_process_noise_position
    << ", foot_sensor_noise_position: " << f.foot_sensor_noise_position
    << ", foot_sensor_noise_velocity: " << f.foot_sensor_noise_velocity
    << ", foot_height_sensor_noise: " << f.foot_height_sensor_noise << ", foot_radius: " << f.foot_radius
    << ", rolling_feet: " << (f.rolling_feet ? "true" : "false")
    << ", contact_force_threshold: " << f.contact_force_threshold << ", stance_ramp_fraction: " << f.stance_ramp_fraction
    << ", measured_contact_trust: " << f.measured_contact_trust << ", low_trust_noise_gain: " << f.low_trust_noise_gain
    << "}\n";
  const estimation::SensorCheckConfig& k = c.sensor_check;
  s << "sensor_check: {max_gyro: " << k.max_gyro << ", max_accel: " << k.max_accel
    << ", quaternion_norm_tolerance: " << k.quaternion_norm_tolerance << ", joint_limit_margin: " << k.joint_limit_margin
    << ", max_joint_speed: " << k.max_joint_speed << ", max_foot_force: " << k.max_foot_force
    << ", frozen_imu_samples: " << k.frozen_imu_samples << "}\n";
  s << "command_limits: {max_vx: " << c.command_limits.max_vx << ", max_vy: " << c.command_limits.max_vy
    << ", max_yaw_rate: " << c.command_limits.max_yaw_rate << ", max_accel: " << c.command_limits.max_accel
    << ", max_yaw_accel: " << c.command_limits.max_yaw_accel << "}\n";
  return s.str();
}

}  // namespace quietstep::control
