#include "quietstep/robot/mujoco_robot.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace quietstep::robot {

namespace {

constexpr int kFreeQpos = 7;

int requireId(const mjModel* m, int type, const std::string& name, const std::string& what) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("sim: the scene has no " + what + " named '" + name + "'");
  return id;
}

std::string jointBaseName(int i) {
  const Leg leg = legFromIndex(i / 3);
  const JointRole role = static_cast<JointRole>(i % 3);
  return std::string(legName(leg)) + "_" + std::string(jointRoleName(role));
}

bool finiteCommand(const LowCommand& c) {
  for (const auto& j : c.joints) {
    if (!std::isfinite(j.q_des) || !std::isfinite(j.qd_des) || !std::isfinite(j.tau_ff) || !std::isfinite(j.kp) ||
        !std::isfinite(j.kd))
      return false;
  }
  return true;
}

// The sensor model's configuration errors as the simulator's.
SensorModel makeSensorModel(const MujocoRobotConfig& config) {
  try {
    return SensorModel(config.sensors, config.seed);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("sim: ") + e.what());
  }
}

}  // namespace

MujocoRobotConfig MujocoRobotConfig::ideal(const std::string& scene_path, const std::string& keyframe) {
  MujocoRobotConfig c;
  c.scene_path = scene_path;
  c.initial_keyframe = keyframe;
  c.command_delay = 0.0;
  c.sensors = SensorModelConfig::ideal();
  c.motors.torque_speed_limit = false;
  return c;
}

MujocoRobot::MujocoRobot(const MujocoRobotConfig& config) : config_(config), sensor_model_(makeSensorModel(config)) {
  if (!(config.physics_dt > 0.0 && config.physics_dt <= 0.01))
    throw std::runtime_error("sim: physics_dt must be in (0, 0.01] s");
  if (!(config.command_delay >= 0.0 && config.command_delay <= 0.1))
    throw std::runtime_error("sim: command_delay must be in [0, 0.1] s");
  try {
    config.motors.validate();
    config.mismatch.validate();
    for (const SensorFault& fault : config.sensor_faults) sensor_model_.addFault(fault);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("sim: ") + e.what());
  }
  char error[1000] = "";
  model_ = mj_loadXML(config.scene_path.c_str(), nullptr, error, sizeof(error));
  if (model_ == nullptr) throw std::runtime_error("sim: cannot load scene '" + config.scene_path + "': " + error);
  model_->opt.timestep = config.physics_dt;
  data_ = mj_makeData(model_);
  try {
    lookUpIds();
    // Before the keyframe reset: mj_setConst (inside) recomputes constants at qpos0.
    if (config.mismatch.any())
      applyModelMismatch(config.mismatch, model_, data_, trunk_body_, foot_geom_.data(), kNumLegs);
    if (!config.initial_keyframe.empty()) {
      const int key = requireId(model_, mjOBJ_KEY, config.initial_keyframe, "keyframe");
      mj_resetDataKeyframe(model_, data_, key);
    }
  } catch (...) {
    mj_deleteData(data_);
    mj_deleteModel(model_);
    throw;
  }
  active_ = LowCommand::damping(0.0);
  mj_forward(model_, data_);
  touchdown_monitor_ = TouchdownMonitor(model_, std::vector<int>(foot_geom_.begin(), foot_geom_.end()));
}

MujocoRobot::~MujocoRobot() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

void MujocoRobot::lookUpIds() {
  trunk_body_ = requireId(model_, mjOBJ_BODY, "trunk", "body");
  for (int i = 0; i < kNumJoints; ++i) {
    const int j = requireId(model_, mjOBJ_JOINT, jointBaseName(i) + "_joint", "joint");
    qpos_adr_[i] = model_->jnt_qposadr[j];
    qvel_adr_[i] = model_->jnt_dofadr[j];
    actuator_[i] = requireId(model_, mjOBJ_ACTUATOR, jointBaseName(i), "actuator");
  }
  for (Leg leg : kAllLegs) {
    const std::string name(legName(leg));
    foot_geom_[legIndex(leg)] = requireId(model_, mjOBJ_GEOM, name + "_foot", "geom");
    foot_site_[legIndex(leg)] = requireId(model_, mjOBJ_SITE, name + "_foot", "site");
    foot_sensor_[legIndex(leg)] = requireId(model_, mjOBJ_SENSOR, name + "_foot_force", "sensor");
  }
  sensor_quat_ = requireId(model_, mjOBJ_SENSOR, "imu_quat", "sensor");
  sensor_gyro_ = requireId(model_, mjOBJ_SENSOR, "imu_gyro", "sensor");
  sensor_acc_ = requireId(model_, mjOBJ_SENSOR, "imu_acc", "sensor");
}

double MujocoRobot::time() const { return data_->time; }

void MujocoRobot::write(const LowCommand& command) {
  LowCommand accepted = command;
  if (!finiteCommand(command)) {
    ++rejected_commands_;
    accepted = LowCommand::damping(1.0);
  }
  pending_.push_back({data_->time + config_.command_delay, accepted});
}

void MujocoRobot::step(double duration) {
  const long steps = std::lround(duration / config_.physics_dt);
  Vec3 accel_sum = Vec3::Zero();
  for (long s = 0; s < steps; ++s) {
    physicsStep();
    // mj_step's sensors are those of the step just taken (computed before integrating).
    accel_sum += Vec3(data_->sensordata + model_->sensor_adr[sensor_acc_]);
  }
  if (steps > 0) mean_accel_ = accel_sum / static_cast<double>(steps);
  // mj_step leaves derived quantities (sensors, contacts, site poses) one step
  // behind the state; recompute them so read() and groundTruth() agree with qpos.
  mj_forward(model_, data_);
}

void MujocoRobot::physicsStep() {
  // Commands take effect once their delay has elapsed (a tiny epsilon absorbs rounding).
  while (!pending_.empty() && pending_.front().apply_time <= data_->time + 1e-9) {
    active_ = pending_.front().command;
    pending_.pop_front();
  }
  applyMotorLaw();
  applyExternalForces();
  mj_step(model_, data_);
  touchdown_monitor_.update(model_, data_);
}

void MujocoRobot::applyMotorLaw() {
  for (int i = 0; i < kNumJoints; ++i) {
    const double q = data_->qpos[qpos_adr_[i]];
    const double qd = data_->qvel[qvel_adr_[i]];
    const int a = actuator_[i];
    const double limit = model_->actuator_ctrlrange[2 * a + 1];
    const double tau =
        config_.motors.torque_speed_limit
            ? saturateMotorTorque(motorTorque(active_.joints[i], q, qd), qd, limit, config_.motors.no_load_speed[i % 3],
                                  config_.motors.corner_fraction)
            : std::clamp(motorTorque(active_.joints[i], q, qd), -limit, limit);
    data_->ctrl[a] = tau;
    applied_torque_[i] = tau;
  }
}

Vec12 MujocoRobot::rotorInertia() const {
  Vec12 inertia;
  for (int i = 0; i < kNumJoints; ++i) inertia[i] = model_->dof_armature[qvel_adr_[i]];
  return inertia;
}

Vec3 MujocoRobot::pointWorld(int body, const Vec3& point_body) const {
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(data_->xmat + 9 * body);
  return Vec3(data_->xpos + 3 * body) + R * point_body;
}

void MujocoRobot::addForceAtPoint(int body, const Vec3& point_world, const Vec3& force_world) {
  // xfrc_applied acts at the body COM: move the force there with its moment.
  const Vec3 lever = point_world - Vec3(data_->xipos + 3 * body);
  const Vec3 torque = lever.cross(force_world);
  for (int k = 0; k < 3; ++k) {
    data_->xfrc_applied[6 * body + k] += force_world[k];
    data_->xfrc_applied[6 * body + 3 + k] += torque[k];
  }
}

void MujocoRobot::applyExternalForces() {
  mju_zero(data_->xfrc_applied, 6 * model_->nbody);
  // data_->time is a running sum of physics_dt and drifts by a few ulp; the epsilon (as for
  // the commands) keeps a window [start, start + duration) at exactly duration / dt steps.
  const double t = data_->time + 1e-9;
  for (const auto& [body, f] : forces_) {
    if (t >= f.start && t < f.start + f.duration) addForceAtPoint(body, pointWorld(body, f.point_body), f.force_world);
  }
  if (fields_.empty()) return;
  const GroundTruth truth = groundTruth();
  for (const auto& entry : fields_) {
    const Vec3 force = entry.field(truth);
    if (force.allFinite()) addForceAtPoint(entry.body, pointWorld(entry.body, entry.point_body), force);
  }
}

void MujocoRobot::addExternalForce(const ExternalForce& force) {
  if (!force.force_world.allFinite() || !force.point_body.allFinite() || !(force.duration >= 0.0))
    throw std::runtime_error("sim: external force on '" + force.body + "' has non-finite values or negative duration");
  forces_.emplace_back(requireId(model_, mjOBJ_BODY, force.body, "body"), force);
}

ExternalForce MujocoRobot::forceAtSite(const std::string& site, const Vec3& force_world, double start,
                                       double duration) const {
  const int id = requireId(model_, mjOBJ_SITE, site, "site");
  ExternalForce f;
  f.body = mj_id2name(model_, mjOBJ_BODY, model_->site_bodyid[id]);
  f.point_body = Vec3(model_->site_pos + 3 * id);
  f.force_world = force_world;
  f.start = start;
  f.duration = duration;
  return f;
}

void MujocoRobot::addForceField(const std::string& body, const Vec3& point_body, ForceField field) {
  fields_.push_back({requireId(model_, mjOBJ_BODY, body, "body"), point_body, std::move(field)});
}

SensorData MujocoRobot::readExact() const {
  SensorData s;
  s.time = data_->time;
  const mjtNum* quat = data_->sensordata + model_->sensor_adr[sensor_quat_];
  s.imu_orientation = Quat(quat[0], quat[1], quat[2], quat[3]).normalized();
  s.imu_gyro_body = Vec3(data_->sensordata + model_->sensor_adr[sensor_gyro_]);
  // Contact impulses last one physics step: the accelerometer reports the mean over the
  // last step() (an IMU's anti-aliasing filter), not a 500 Hz sample of 1 ms spikes.
  s.imu_accel_body = mean_accel_ ? *mean_accel_ : Vec3(data_->sensordata + model_->sensor_adr[sensor_acc_]);
  for (int i = 0; i < kNumJoints; ++i) {
    s.q[i] = data_->qpos[qpos_adr_[i]];
    s.qd[i] = data_->qvel[qvel_adr_[i]];
  }
  s.tau_est = applied_torque_;
  for (Leg leg : kAllLegs) s.foot_force[legIndex(leg)] = data_->sensordata[model_->sensor_adr[foot_sensor_[legIndex(leg)]]];
  return s;
}

SensorData MujocoRobot::read() { return sensor_model_.apply(readExact()); }

GroundTruth MujocoRobot::groundTruth() const {
  GroundTruth g;
  g.time = data_->time;
  RobotState& st = g.state;
  st.position_world = Vec3(data_->qpos);
  st.orientation = Quat(data_->qpos[3], data_->qpos[4], data_->qpos[5], data_->qpos[6]).normalized();
  st.velocity_world = Vec3(data_->qvel);
  st.omega_body = Vec3(data_->qvel + 3);
  for (int i = 0; i < kNumJoints; ++i) {
    st.q[i] = data_->qpos[qpos_adr_[i]];
    st.qd[i] = data_->qvel[qvel_adr_[i]];
  }
  for (Leg leg : kAllLegs) {
    const int l = legIndex(leg);
    g.foot_position_world[l] = Vec3(data_->site_xpos + 3 * foot_site_[l]);
    mjtNum vel[6];
    mj_objectVelocity(model_, data_, mjOBJ_SITE, foot_site_[l], vel, 0);
    g.foot_velocity_world[l] = Vec3(vel + 3);
  }
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    bool is_foot = false;
    for (int l = 0; l < kNumLegs; ++l) {
      if (con.geom1 == foot_geom_[l] || con.geom2 == foot_geom_[l]) {
        mjtNum f[6];
        mj_contactForce(model_, data_, c, f);
        g.foot_normal_force[l] += f[0];
        is_foot = true;
      }
    }
    const bool robot1 = model_->body_rootid[model_->geom_bodyid[con.geom1]] == trunk_body_;
    const bool robot2 = model_->body_rootid[model_->geom_bodyid[con.geom2]] == trunk_body_;
    if (!is_foot && (robot1 || robot2)) g.non_foot_contact = true;
  }
  return g;
}

}  // namespace quietstep::robot
