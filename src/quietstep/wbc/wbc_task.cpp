#include "quietstep/wbc/wbc_task.h"

#include "quietstep/common/so3.h"
#include "quietstep/model/robot_model.h"

namespace quietstep::wbc {

namespace {

WbcTask makeTask(std::string name, const Vec3& error, const Vec3& velocity, const LinearTarget& target,
                 const TaskGains& gains) {
  WbcTask t;
  t.name = std::move(name);
  t.pos_error = error;
  t.vel_des = target.velocity_world;
  t.acc_cmd = target.acceleration_world + gains.kp.cwiseProduct(error) +
              gains.kd.cwiseProduct(target.velocity_world - velocity);
  return t;
}

}  // namespace

WbcTask bodyOrientationTask(const RobotState& state, const OrientationTarget& target, const TaskGains& gains) {
  const Mat3 R = state.rotation();
  // World-frame rotation error and world-frame angular velocity: no frame mixing.
  const Vec3 error = so3::log(target.rotation * R.transpose());
  const Vec3 omega_world = R * state.omega_body;
  LinearTarget as_linear{Vec3::Zero(), target.omega_world, target.angular_acceleration_world};
  WbcTask t = makeTask("body_orientation", error, omega_world, as_linear, gains);
  t.jacobian = MatX::Zero(3, kNumDofs);
  t.jacobian.block<3, 3>(0, 3) = R;  // omega_world = R omega_body
  t.jdot_qdot = Vec3::Zero();        // d/dt (R w_b) = R dw_b, as R [w_b]x w_b = 0
  return t;
}

WbcTask bodyPositionTask(const RobotState& state, const LinearTarget& target, const TaskGains& gains) {
  const Vec3 error = target.position_world - state.position_world;
  WbcTask t = makeTask("body_position", error, state.velocity_world, target, gains);
  t.jacobian = MatX::Zero(3, kNumDofs);
  t.jacobian.block<3, 3>(0, 0).setIdentity();  // the free joint's linear velocity is world-frame
  t.jdot_qdot = Vec3::Zero();
  return t;
}

WbcTask footPositionTask(const model::RobotModel& model, Leg leg, const LinearTarget& target, const TaskGains& gains) {
  const Vec3 error = target.position_world - model.footPosition(leg);
  WbcTask t = makeTask(std::string(legName(leg)) + "_foot", error, model.footVelocity(leg), target, gains);
  t.jacobian = model.footJacobian(leg);
  t.jdot_qdot = model.footJdotQdot(leg);
  return t;
}

void describe(SettingsVisitor& v, TaskGains& s) {
  v.field("kp", s.kp, {0.0, 5000.0}, "1/s^2, per axis");
  v.field("kd", s.kd, {0.0, 500.0}, "1/s, per axis");
}

}  // namespace quietstep::wbc
