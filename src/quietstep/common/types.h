#pragma once
// Common value types. Fixed-size Eigen aliases only; no heavy templates here.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace quietstep {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Vec18 = Eigen::Matrix<double, 18, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
using Mat18 = Eigen::Matrix<double, 18, 18>;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
using Quat = Eigen::Quaterniond;  // constructed as Quat(w, x, y, z), like MuJoCo's order

// Number of generalised velocities of the floating-base quadruped:
// 6 base (linear world velocity, angular body velocity) + 12 joints.
inline constexpr int kNumBaseDofs = 6;
inline constexpr int kNumJoints = 12;
inline constexpr int kNumDofs = kNumBaseDofs + kNumJoints;

// Floating-base state of the robot, in the conventions of docs/conventions.md.
struct RobotState {
  Vec3 position_world = Vec3::Zero();       // trunk frame origin
  Quat orientation = Quat::Identity();      // body -> world
  Vec3 velocity_world = Vec3::Zero();       // trunk origin velocity
  Vec3 omega_body = Vec3::Zero();           // angular velocity in the body frame
  Vec12 q = Vec12::Zero();                  // joint angles, Unitree order
  Vec12 qd = Vec12::Zero();                 // joint velocities

  Mat3 rotation() const { return orientation.toRotationMatrix(); }
  Vec3 omegaWorld() const { return rotation() * omega_body; }
  Vec3 velocityBody() const { return rotation().transpose() * velocity_world; }
};

}  // namespace quietstep
