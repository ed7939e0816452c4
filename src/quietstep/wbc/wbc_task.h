#pragma once
// One whole-body task: a Jacobian with its bias J̇q̇, the commanded task
// acceleration for WBIC, and the position error and desired velocity for the
// kinematic pass that makes joint position/velocity commands (KinWBC).
// One small function builds each task (after legged_control's WbcBase).
#include <string>

#include "quietstep/common/legs.h"
#include "quietstep/common/settings.h"
#include "quietstep/common/types.h"

namespace quietstep::model {
class RobotModel;
}

namespace quietstep::wbc {

struct WbcTask {
  std::string name;
  MatX jacobian;    // rows x 18, w.r.t. [v_world, omega_body, qd]
  VecX jdot_qdot;   // rows
  VecX acc_cmd;     // rows: a_des + Kp e + Kd (v_des - v)
  VecX pos_error;   // rows: e = x_des - x (world frame)
  VecX vel_des;     // rows: v_des
};

struct TaskGains {
  Vec3 kp = Vec3::Zero();
  Vec3 kd = Vec3::Zero();
};
void describe(SettingsVisitor& v, TaskGains& s);

struct LinearTarget {
  Vec3 position_world = Vec3::Zero();
  Vec3 velocity_world = Vec3::Zero();
  Vec3 acceleration_world = Vec3::Zero();
};

struct OrientationTarget {
  Mat3 rotation = Mat3::Identity();           // desired body -> world
  Vec3 omega_world = Vec3::Zero();
  Vec3 angular_acceleration_world = Vec3::Zero();
};

// Trunk orientation; error so3 log(R_des R^T) and angular velocity, both world frame.
WbcTask bodyOrientationTask(const RobotState& state, const OrientationTarget& target, const TaskGains& gains);
// Trunk origin position, world frame.
WbcTask bodyPositionTask(const RobotState& state, const LinearTarget& target, const TaskGains& gains);
// A swing foot's position, world frame (model must be updated at the current state).
WbcTask footPositionTask(const model::RobotModel& model, Leg leg, const LinearTarget& target, const TaskGains& gains);

}  // namespace quietstep::wbc
