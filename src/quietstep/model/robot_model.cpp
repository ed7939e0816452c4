#include "quietstep/model/robot_model.h"

#include <mujoco/mujoco.h>

#include <Eigen/LU>

#include <string>

#include "quietstep/common/so3.h"

namespace quietstep::model {

namespace {

constexpr int kFreeQpos = 7;  // position (3) + quaternion (4)
using RowMajor3xN = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;

int requireId(const mjModel* m, int type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw ModelError("model: the MJCF has no " + std::string(type == mjOBJ_SITE ? "site" : "object") +
                               " named '" + name + "'");
  return id;
}

std::string jointName(Leg leg, JointRole role) {
  return std::string(legName(leg)) + "_" + std::string(jointRoleName(role)) + "_joint";
}

}  // namespace

RobotModel::RobotModel(const std::string& mjcf_path) {
  char error[1000] = "";
  model_ = mj_loadXML(mjcf_path.c_str(), nullptr, error, sizeof(error));
  if (model_ == nullptr) throw ModelError("model: cannot load '" + mjcf_path + "': " + error);
  if (model_->nv != kNumDofs || model_->nq != kFreeQpos + kNumJoints) {
    const int nv = model_->nv;
    mj_deleteModel(model_);
    throw ModelError("model: '" + mjcf_path + "' must have a free base and 12 joints (nv = 18), found nv = " +
                     std::to_string(nv));
  }
  data_ = mj_makeData(model_);
  try {
    readGeometry();
  } catch (...) {
    mj_deleteData(data_);
    mj_deleteModel(model_);
    throw;
  }
  update(RobotState{});
}

RobotModel::~RobotModel() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

void RobotModel::readGeometry() {
  trunk_body_ = requireId(model_, mjOBJ_BODY, "trunk");
  total_mass_ = mj_getTotalmass(model_);
  // The IMU's position on the trunk (its accelerometer reads the acceleration of that point).
  const int imu = mj_name2id(model_, mjOBJ_SITE, "imu");
  if (imu >= 0 && model_->site_bodyid[imu] == trunk_body_) imu_position_body_ = Vec3(model_->site_pos + 3 * imu);
  for (Leg leg : kAllLegs) {
    for (JointRole role : kAllJointRoles) {
      const int j = requireId(model_, mjOBJ_JOINT, jointName(leg, role));
      const int i = jointIndex(leg, role);
      if (model_->jnt_qposadr[j] != kFreeQpos + i) {
        throw ModelError("model: joint '" + jointName(leg, role) + "' is not at position " + std::to_string(i) +
                         " of the Unitree order (FR, FL, RR, RL; hip, thigh, calf)");
      }
      q_min_[i] = model_->jnt_range[2 * j];
      q_max_[i] = model_->jnt_range[2 * j + 1];
      const int a = requireId(model_, mjOBJ_ACTUATOR,
                              std::string(legName(leg)) + "_" + std::string(jointRoleName(role)));
      tau_max_[i] = model_->actuator_ctrlrange[2 * a + 1];
    }
    const std::string name(legName(leg));
    foot_site_[legIndex(leg)] = requireId(model_, mjOBJ_SITE, name + "_foot");
    const int hip = requireId(model_, mjOBJ_BODY, name + "_hip");
    const int thigh = requireId(model_, mjOBJ_BODY, name + "_thigh");
    const int calf = requireId(model_, mjOBJ_BODY, name + "_calf");
    const int foot_geom = requireId(model_, mjOBJ_GEOM, name + "_foot");
    // Lengths from the kinematics at the zero pose (robust to how bodies were fused).
    mj_resetData(model_, data_);
    mj_kinematics(model_, data_);
    const Vec3 thigh_pos(data_->xpos + 3 * thigh), calf_pos(data_->xpos + 3 * calf);
    const Vec3 foot_pos(data_->site_xpos + 3 * foot_site_[legIndex(leg)]);
    LegGeometry& g = legs_[legIndex(leg)];
    g.hip_body = Vec3(data_->xpos + 3 * hip) - Vec3(data_->xpos + 3 * trunk_body_);
    g.thigh_offset_y = thigh_pos.y() - Vec3(data_->xpos + 3 * hip).y();
    g.thigh_length = (calf_pos - thigh_pos).norm();
    g.calf_length = (foot_pos - calf_pos).norm();
    g.foot_radius = model_->geom_size[3 * foot_geom];
  }
}

void RobotModel::setState(const RobotState& state) {
  for (int i = 0; i < 3; ++i) data_->qpos[i] = state.position_world[i];
  so3::quatToWxyz(state.orientation.normalized(), data_->qpos + 3);
  for (int i = 0; i < kNumJoints; ++i) data_->qpos[kFreeQpos + i] = state.q[i];
  for (int i = 0; i < 3; ++i) {
    data_->qvel[i] = state.velocity_world[i];
    data_->qvel[3 + i] = state.omega_body[i];
  }
  for (int i = 0; i < kNumJoints; ++i) data_->qvel[kNumBaseDofs + i] = state.qd[i];
}

void RobotModel::update(const RobotState& state) {
  state_ = state;
  setState(state);
  mj_kinematics(model_, data_);
  mj_comPos(model_, data_);
  mj_crb(model_, data_);
  mj_factorM(model_, data_);
  mj_comVel(model_, data_);
  mj_rne(model_, data_, 0, bias_.data());

  mj_fullM(model_, mass_matrix_.data(), data_->qM);  // symmetric, so storage order does not matter
  Mat18 identity = Mat18::Identity();
  mass_matrix_inverse_ = identity;
  for (int c = 0; c < kNumDofs; ++c) mj_solveM(model_, data_, mass_matrix_inverse_.col(c).data(), identity.col(c).data(), 1);

  computeFeet();
  computeComposite();
}

Vec3 RobotModel::footForceFromTorques(Leg leg, const Vec12& tau) const {
  const int first = 6 + jointIndex(leg, JointRole::Hip);  // the leg's velocity coordinates
  const Mat3 jacobian_leg = feet_[legIndex(leg)].jacobian.block<3, 3>(0, first);
  const Vec3 rhs = bias_.segment<3>(first) - tau.segment<3>(jointIndex(leg, JointRole::Hip));
  const Eigen::FullPivLU<Mat3> lu(jacobian_leg.transpose());
  if (!lu.isInvertible()) return Vec3::Zero();
  return lu.solve(rhs);
}

void RobotModel::computeFeet() {
  RowMajor3xN jac(3, kNumDofs);
  // J̇q̇ is the foot acceleration with q̈ = 0: run the RNE acceleration pass with zero qacc.
  mju_zero(data_->qacc, model_->nv);
  mj_rnePostConstraint(model_, data_);
  for (Leg leg : kAllLegs) {
    FootData& f = feet_[legIndex(leg)];
    const int site = foot_site_[legIndex(leg)];
    f.position = Vec3(data_->site_xpos + 3 * site);
    mj_jacSite(model_, data_, jac.data(), nullptr, site);
    f.jacobian = jac;
    f.velocity = f.jacobian * Eigen::Map<const Vec18>(data_->qvel);
    mjtNum acc[6];
    mj_objectAcceleration(model_, data_, mjOBJ_SITE, site, acc, 0);
    // MuJoCo's body accelerations include the -gravity offset of the world (as an
    // accelerometer measures); remove it.
    f.jdot_qdot = Vec3(acc + 3) + Vec3(model_->opt.gravity);
  }
}

void RobotModel::computeComposite() {
  // Sum of body inertias moved to the whole-robot COM (parallel-axis theorem).
  com_world_ = Vec3(data_->subtree_com + 3 * trunk_body_);
  composite_inertia_world_.setZero();
  for (int b = 1; b < model_->nbody; ++b) {
    const double m = model_->body_mass[b];
    if (m <= 0.0) continue;
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(data_->ximat + 9 * b);
    const Mat3 I_local = Vec3(model_->body_inertia + 3 * b).asDiagonal();
    const Vec3 r = Vec3(data_->xipos + 3 * b) - com_world_;
    composite_inertia_world_ += R * I_local * R.transpose() + m * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
  }
}

void RobotModel::compositeAtPose(const Vec12& q, Vec3& com_body, Mat3& inertia_body) {
  RobotState s;
  s.q = q;
  const RobotState saved = state_;
  update(s);
  com_body = com_world_;
  inertia_body = composite_inertia_world_;
  update(saved);
}

std::array<Vec3, kNumLegs> RobotModel::footPositionsBody(const Vec12& q) {
  RobotState s;
  s.q = q;
  const RobotState saved = state_;
  update(s);
  std::array<Vec3, kNumLegs> feet;
  for (Leg leg : kAllLegs) feet[legIndex(leg)] = footPosition(leg);
  update(saved);
  return feet;
}

}  // namespace quietstep::model
