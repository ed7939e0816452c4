// WBC task construction against independent references: Jacobians and J̇q̇ by central
// finite differences of MuJoCo's own kinematics (the free joint moved by mj_integratePos),
// rotation vectors by Eigen's angle-axis conversion, and the task commands against the
// formula a_des + Kp e + Kd (v_des - v) evaluated on hand-built states.
#include <gtest/gtest.h>

#include <random>

#include "quietstep/common/so3.h"
#include "quietstep/model/robot_model.h"
#include "quietstep/wbc/wbc_task.h"
#include "support/test_paths.h"
#include "wbc/wbc_test_support.h"

namespace quietstep::wbc {
namespace {

using support::MujocoProbe;
using support::randomState;
using support::rotationVector;
using support::velocityVector;

constexpr double kStep = 1e-6;  // central differences: O(h^2) truncation, O(eps/h) round-off

class WbcTaskTest : public ::testing::Test {
 protected:
  model::RobotModel model_{quietstep::test::go1Model()};
  MujocoProbe probe_{model_.mujocoModel()};
  std::mt19937 rng_{2024};
};

// World angular velocity of the trunk while the configuration moves along v, from the
// trunk rotations MuJoCo computes at t +- h: R(t+h) R(t-h)^T = exp(2h omega_world).
Vec3 trunkAngularVelocityFd(MujocoProbe& probe, const RobotState& s, const Vec18& v) {
  probe.setConfiguration(probe.integrate(s, v, kStep));
  const Mat3 R_plus = probe.trunkRotation();
  probe.setConfiguration(probe.integrate(s, v, -kStep));
  const Mat3 R_minus = probe.trunkRotation();
  return rotationVector(R_plus * R_minus.transpose()) / (2 * kStep);
}

Vec3 trunkVelocityFd(MujocoProbe& probe, const RobotState& s, const Vec18& v) {
  probe.setConfiguration(probe.integrate(s, v, kStep));
  const Vec3 p_plus = probe.trunkPosition();
  probe.setConfiguration(probe.integrate(s, v, -kStep));
  return (p_plus - probe.trunkPosition()) / (2 * kStep);
}

Vec3 footVelocityFd(MujocoProbe& probe, const RobotState& s, const Vec18& v, Leg leg) {
  probe.setConfiguration(probe.integrate(s, v, kStep));
  const Vec3 p_plus = probe.footPosition(leg);
  probe.setConfiguration(probe.integrate(s, v, -kStep));
  return (p_plus - probe.footPosition(leg)) / (2 * kStep);
}

TEST_F(WbcTaskTest, OrientationJacobianMapsGeneralisedVelocityToWorldAngularVelocity) {
  for (int trial = 0; trial < 8; ++trial) {
    const RobotState s = randomState(rng_);
    const WbcTask task = bodyOrientationTask(s, OrientationTarget{}, TaskGains{});
    ASSERT_EQ(task.jacobian.rows(), 3);
    ASSERT_EQ(task.jacobian.cols(), kNumDofs);
    // Column by column, so a wrong column (e.g. R^T, or the identity on the body rates) shows up.
    for (int i = 0; i < kNumDofs; ++i) {
      const Vec3 fd = trunkAngularVelocityFd(probe_, s, Vec18::Unit(i));
      EXPECT_LT((task.jacobian.col(i) - fd).norm(), 1e-7) << "trial " << trial << " dof " << i;
    }
    const Vec18 v = velocityVector(s);
    const Vec3 fd = trunkAngularVelocityFd(probe_, s, v);
    EXPECT_LT((task.jacobian * v - fd).norm(), 1e-7 * (1.0 + fd.norm())) << "trial " << trial;
  }
}

TEST_F(WbcTaskTest, OrientationBiasIsTheRateOfChangeOfJacobianTimesVelocity) {
  // Along the motion with q̈ = 0 (omega_body constant), d/dt (J(q) q̇) = J̇ q̇.
  for (int trial = 0; trial < 8; ++trial) {
    const RobotState s = randomState(rng_);
    const Vec18 v = velocityVector(s);
    const WbcTask task = bodyOrientationTask(s, OrientationTarget{}, TaskGains{});
    const Vec3 w_plus = bodyOrientationTask(probe_.integrate(s, v, kStep), {}, {}).jacobian * v;
    const Vec3 w_minus = bodyOrientationTask(probe_.integrate(s, v, -kStep), {}, {}).jacobian * v;
    const Vec3 fd = (w_plus - w_minus) / (2 * kStep);
    ASSERT_EQ(task.jdot_qdot.size(), 3);
    EXPECT_LT((task.jdot_qdot - fd).norm(), 1e-6 * (1.0 + v.norm())) << "trial " << trial;
  }
}

TEST_F(WbcTaskTest, BodyPositionJacobianAndBiasMatchFiniteDifferences) {
  for (int trial = 0; trial < 8; ++trial) {
    const RobotState s = randomState(rng_);
    const WbcTask task = bodyPositionTask(s, LinearTarget{}, TaskGains{});
    ASSERT_EQ(task.jacobian.rows(), 3);
    ASSERT_EQ(task.jacobian.cols(), kNumDofs);
    for (int i = 0; i < kNumDofs; ++i) {
      const Vec3 fd = trunkVelocityFd(probe_, s, Vec18::Unit(i));
      EXPECT_LT((task.jacobian.col(i) - fd).norm(), 1e-7) << "trial " << trial << " dof " << i;
    }
    const Vec18 v = velocityVector(s);
    const Vec3 p_dot_plus = bodyPositionTask(probe_.integrate(s, v, kStep), {}, {}).jacobian * v;
    const Vec3 p_dot_minus = bodyPositionTask(probe_.integrate(s, v, -kStep), {}, {}).jacobian * v;
    EXPECT_LT((task.jdot_qdot - (p_dot_plus - p_dot_minus) / (2 * kStep)).norm(), 1e-6);
  }
}

TEST_F(WbcTaskTest, FootJacobianAndBiasMatchFiniteDifferences) {
  for (int trial = 0; trial < 5; ++trial) {
    const RobotState s = randomState(rng_);
    const Vec18 v = velocityVector(s);
    for (Leg leg : kAllLegs) {
      model_.update(s);
      const WbcTask task = footPositionTask(model_, leg, LinearTarget{}, TaskGains{});
      ASSERT_EQ(task.jacobian.rows(), 3);
      ASSERT_EQ(task.jacobian.cols(), kNumDofs);
      for (int i = 0; i < kNumDofs; ++i) {
        const Vec3 fd = footVelocityFd(probe_, s, Vec18::Unit(i), leg);
        EXPECT_LT((task.jacobian.col(i) - fd).norm(), 1e-7) << legName(leg) << " dof " << i;
      }
      // J̇ q̇: the rate of change of the task's own J(q(t)) q̇ along q̇ with q̈ = 0.
      model_.update(probe_.integrate(s, v, kStep));
      const Vec3 xd_plus = footPositionTask(model_, leg, {}, {}).jacobian * v;
      model_.update(probe_.integrate(s, v, -kStep));
      const Vec3 xd_minus = footPositionTask(model_, leg, {}, {}).jacobian * v;
      const Vec3 fd = (xd_plus - xd_minus) / (2 * kStep);
      EXPECT_LT((task.jdot_qdot - fd).norm(), 1e-5 * (1.0 + fd.norm())) << legName(leg) << " trial " << trial;
      // The bias is not negligible at these speeds, so the comparison above has teeth.
      EXPECT_GT(fd.norm(), 0.1) << legName(leg) << " trial " << trial;
    }
  }
}

TEST_F(WbcTaskTest, OrientationErrorIsTheWorldFrameRotationFromCurrentToDesired) {
  // Desired yaw 0.1 rad, robot at yaw 0: the error must point +z (turn left to reach it).
  {
    RobotState s;
    OrientationTarget target;
    target.rotation = so3::rotationZ(0.1);
    const WbcTask task = bodyOrientationTask(s, target, TaskGains{});
    EXPECT_LT((task.pos_error - Vec3(0.0, 0.0, 0.1)).norm(), 1e-12) << task.pos_error.transpose();
  }
  // A tilted, yawed target and a current attitude rotated from it by -phi about world axes:
  // R = exp(-phi) R_des, so R_des R^T = exp(phi) and the error is exactly +phi, in world axes.
  const Mat3 R_des = (Eigen::AngleAxisd(1.2, Vec3::UnitZ()) * Eigen::AngleAxisd(0.3, Vec3::UnitY()) *
                      Eigen::AngleAxisd(-0.2, Vec3::UnitX()))
                         .toRotationMatrix();
  for (const Vec3& phi : {Vec3(0.0, 0.0, 0.05), Vec3(0.0, 0.0, -0.2), Vec3(0.03, -0.02, 0.08)}) {
    RobotState s;
    s.orientation = Quat(Eigen::AngleAxisd(-phi.norm(), phi.normalized()).toRotationMatrix() * R_des);
    OrientationTarget target;
    target.rotation = R_des;
    const WbcTask task = bodyOrientationTask(s, target, TaskGains{});
    EXPECT_LT((task.pos_error - phi).norm(), 1e-12) << task.pos_error.transpose() << " vs " << phi.transpose();
    // The body-frame vector differs here, so this test tells the frames apart.
    EXPECT_GT((s.rotation().transpose() * phi - phi).norm(), 1e-2 * phi.norm());
  }
}

TEST_F(WbcTaskTest, OrientationErrorShrinksWhenTheTrunkTurnsAlongIt) {
  // The error and J q̇ must share frame and sign: turning at omega_world = e for a short time dt
  // leaves (1 - dt) e. MuJoCo moves the trunk, the task measures the error again.
  const Mat3 R_des =
      (Eigen::AngleAxisd(-0.7, Vec3::UnitZ()) * Eigen::AngleAxisd(0.2, Vec3::UnitX())).toRotationMatrix();
  const Vec3 phi(0.04, 0.03, -0.1);
  RobotState s;
  s.orientation = Quat(Eigen::AngleAxisd(-phi.norm(), phi.normalized()).toRotationMatrix() * R_des);
  OrientationTarget target;
  target.rotation = R_des;
  const WbcTask task = bodyOrientationTask(s, target, TaskGains{});
  // omega_body such that J q̇ = e.
  const MatX J_rot = task.jacobian.middleCols<3>(3);
  Vec18 v = Vec18::Zero();
  v.segment<3>(3) = J_rot.colPivHouseholderQr().solve(task.pos_error);
  ASSERT_LT((task.jacobian * v - task.pos_error).norm(), 1e-12);
  const double dt = 1e-3;
  const WbcTask later = bodyOrientationTask(probe_.integrate(s, v, dt), target, TaskGains{});
  EXPECT_LT((later.pos_error - (1.0 - dt) * task.pos_error).norm(), 1e-7);
}

TEST_F(WbcTaskTest, OrientationCommandIsFeedforwardPlusPdInWorldFrame) {
  const Mat3 R_des = (Eigen::AngleAxisd(0.4, Vec3::UnitZ()) * Eigen::AngleAxisd(0.1, Vec3::UnitY())).toRotationMatrix();
  const Vec3 phi(0.02, -0.05, 0.06);
  RobotState s;
  s.orientation = Quat(Eigen::AngleAxisd(-phi.norm(), phi.normalized()).toRotationMatrix() * R_des);
  s.omega_body = Vec3(0.3, -0.2, 0.5);
  OrientationTarget target;
  target.rotation = R_des;
  target.omega_world = Vec3(0.1, 0.0, -0.4);
  target.angular_acceleration_world = Vec3(1.0, 2.0, -3.0);
  const TaskGains gains{Vec3(10, 20, 30), Vec3(1, 2, 3)};
  const WbcTask task = bodyOrientationTask(s, target, gains);
  const Vec3 omega_world = s.rotation() * s.omega_body;
  const Vec3 expected = target.angular_acceleration_world + gains.kp.cwiseProduct(phi) +
                        gains.kd.cwiseProduct(target.omega_world - omega_world);
  EXPECT_LT((task.acc_cmd - expected).norm(), 1e-10) << task.acc_cmd.transpose() << " vs " << expected.transpose();
  EXPECT_LT((task.vel_des - target.omega_world).norm(), 1e-15);
  EXPECT_LT((task.pos_error - phi).norm(), 1e-12);
  // The damping acts on the world rate, not the body rate (they differ by R here).
  EXPECT_GT((omega_world - s.omega_body).norm(), 1e-2);
}

TEST_F(WbcTaskTest, BodyPositionCommandIsFeedforwardPlusPd) {
  RobotState s;
  s.position_world = Vec3(0.1, -0.2, 0.28);
  s.velocity_world = Vec3(0.5, 0.1, -0.05);
  s.orientation = Quat(Eigen::AngleAxisd(0.8, Vec3::UnitZ()));  // must not matter: world frame
  LinearTarget target;
  target.position_world = Vec3(0.15, -0.18, 0.30);
  target.velocity_world = Vec3(0.6, 0.0, 0.0);
  target.acceleration_world = Vec3(0.2, -0.1, 0.0);
  const TaskGains gains{Vec3(100, 50, 200), Vec3(10, 5, 20)};
  const WbcTask task = bodyPositionTask(s, target, gains);
  const Vec3 e(0.05, 0.02, 0.02);
  const Vec3 expected(0.2 + 100 * 0.05 + 10 * 0.1, -0.1 + 50 * 0.02 + 5 * -0.1, 0.0 + 200 * 0.02 + 20 * 0.05);
  EXPECT_LT((task.pos_error - e).norm(), 1e-12);
  EXPECT_LT((task.vel_des - target.velocity_world).norm(), 1e-15);
  EXPECT_LT((task.acc_cmd - expected).norm(), 1e-10) << task.acc_cmd.transpose();
}

TEST_F(WbcTaskTest, FootCommandUsesTheMeasuredFootPositionAndVelocity) {
  for (int trial = 0; trial < 3; ++trial) {
    const RobotState s = randomState(rng_);
    model_.update(s);
    for (Leg leg : kAllLegs) {
      probe_.setConfiguration(s);  // (the finite differences below move the probe)
      LinearTarget target;
      target.position_world = probe_.footPosition(leg) + Vec3(0.03, -0.02, 0.05);
      target.velocity_world = Vec3(0.4, 0.1, 0.8);
      target.acceleration_world = Vec3(-2.0, 0.5, 3.0);
      const TaskGains gains{Vec3(500, 400, 300), Vec3(10, 20, 30)};
      const WbcTask task = footPositionTask(model_, leg, target, gains);
      const Vec3 v_fd = footVelocityFd(probe_, s, velocityVector(s), leg);
      const Vec3 e(0.03, -0.02, 0.05);
      const Vec3 expected =
          target.acceleration_world + gains.kp.cwiseProduct(e) + gains.kd.cwiseProduct(target.velocity_world - v_fd);
      EXPECT_LT((task.pos_error - e).norm(), 1e-12) << legName(leg);
      EXPECT_LT((task.vel_des - target.velocity_world).norm(), 1e-15) << legName(leg);
      EXPECT_LT((task.acc_cmd - expected).norm(), 1e-6) << legName(leg);
      EXPECT_NE(task.name.find(legName(leg)), std::string::npos) << task.name;
    }
  }
}

}  // namespace
}  // namespace quietstep::wbc
