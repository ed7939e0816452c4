// Analytic leg kinematics against MuJoCo (RobotModel::footPositionsBody on the MJCF)
// for random joint configurations within the joint limits, its Jacobian against
// central finite differences and MuJoCo's, and the calf angular velocity against MuJoCo's.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <random>

#include "quietstep/model/leg_kinematics.h"
#include "quietstep/model/robot_model.h"
#include "support/test_paths.h"

namespace quietstep::model {
namespace {

Vec12 randomJointsWithinLimits(const RobotModel& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Vec12 q;
  for (int i = 0; i < kNumJoints; ++i) {
    const double lo = model.jointLowerLimits()[i], hi = model.jointUpperLimits()[i];
    q[i] = lo + (hi - lo) * u(rng);
  }
  return q;
}

TEST(LegKinematics, FootPositionMatchesMujocoWithinJointLimits) {
  RobotModel model(test::go1Model());
  std::mt19937 rng(7);
  double worst = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    const Vec12 q = randomJointsWithinLimits(model, rng);
    const std::array<Vec3, kNumLegs> feet_mujoco = model.footPositionsBody(q);
    for (Leg leg : kAllLegs) {
      const FootKinematics fk = legForwardKinematics(model.legGeometry(leg), legJoints(q, leg));
      const double error = (fk.position_body - feet_mujoco[legIndex(leg)]).norm();
      worst = std::max(worst, error);
      ASSERT_LT(error, 1e-9) << legName(leg) << " trial " << trial << " q " << legJoints(q, leg).transpose();
    }
  }
  RecordProperty("worst_position_error_m", std::to_string(worst));
}

TEST(LegKinematics, StandPoseIsBelowTheHips) {
  // The scene's stand keyframe: (0, 0.8, -1.6) on every leg puts the foot centre
  // straight under the thigh joint, 2 * 0.213 * cos(0.8) below it.
  RobotModel model(test::go1Model());
  for (Leg leg : kAllLegs) {
    const LegGeometry& g = model.legGeometry(leg);
    const FootKinematics fk = legForwardKinematics(g, Vec3(0.0, 0.8, -1.6));
    EXPECT_NEAR(fk.position_body.x(), g.hip_body.x(), 1e-12) << legName(leg);
    EXPECT_NEAR(fk.position_body.y(), g.hip_body.y() + g.thigh_offset_y, 1e-12) << legName(leg);
    EXPECT_NEAR(fk.position_body.z(), -2.0 * 0.213 * std::cos(0.8), 1e-9) << legName(leg);
    EXPECT_NEAR(g.thigh_offset_y, 0.08 * leftSign(leg), 1e-12) << legName(leg);
  }
}

TEST(LegKinematics, SignConventions) {
  // docs/conventions.md: a positive hip angle moves the foot towards +y on every leg;
  // a positive thigh angle swings the foot rearward.
  RobotModel model(test::go1Model());
  const Vec3 q0(0.0, 0.8, -1.6);
  for (Leg leg : kAllLegs) {
    const LegGeometry& g = model.legGeometry(leg);
    const Vec3 p0 = legForwardKinematics(g, q0).position_body;
    EXPECT_GT(legForwardKinematics(g, q0 + Vec3(0.1, 0.0, 0.0)).position_body.y(), p0.y()) << legName(leg);
    EXPECT_LT(legForwardKinematics(g, q0 + Vec3(0.0, 0.1, 0.0)).position_body.x(), p0.x()) << legName(leg);
  }
}

TEST(LegKinematics, JacobianMatchesCentralDifferences) {
  RobotModel model(test::go1Model());
  std::mt19937 rng(11);
  constexpr double h = 1e-6;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec12 q = randomJointsWithinLimits(model, rng);
    for (Leg leg : kAllLegs) {
      const LegGeometry& g = model.legGeometry(leg);
      const Vec3 q_leg = legJoints(q, leg);
      Mat3 numeric;
      for (int j = 0; j < 3; ++j) {
        const Vec3 dq = h * Vec3::Unit(j);
        numeric.col(j) = (legForwardKinematics(g, q_leg + dq).position_body -
                          legForwardKinematics(g, q_leg - dq).position_body) / (2.0 * h);
      }
      const Mat3 analytic = legForwardKinematics(g, q_leg).jacobian_body;
      ASSERT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-8) << legName(leg) << " trial " << trial;
    }
  }
}

TEST(LegKinematics, JacobianMatchesMujocoFootJacobian) {
  // The joint columns of MuJoCo's world-frame foot Jacobian, with the trunk at the
  // identity pose, are the trunk-frame leg Jacobian.
  RobotModel model(test::go1Model());
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    RobotState s;
    s.q = randomJointsWithinLimits(model, rng);
    model.update(s);
    for (Leg leg : kAllLegs) {
      const Mat3 mujoco = model.footJacobian(leg).block<3, 3>(0, kNumBaseDofs + jointIndex(leg, JointRole::Hip));
      const Mat3 analytic = legForwardKinematics(model.legGeometry(leg), legJoints(s.q, leg)).jacobian_body;
      ASSERT_LT((analytic - mujoco).cwiseAbs().maxCoeff(), 1e-9) << legName(leg) << " trial " << trial;
    }
  }
}

TEST(LegKinematics, CalfAngularVelocityMatchesMujoco) {
  RobotModel model(test::go1Model());
  const mjModel* m = model.mujocoModel();
  mjData* d = mj_makeData(m);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec12 q = randomJointsWithinLimits(model, rng);
    Vec12 qd;
    for (int i = 0; i < kNumJoints; ++i) qd[i] = u(rng);
    mj_resetData(m, d);  // trunk at the identity orientation, at rest
    for (int i = 0; i < kNumJoints; ++i) {
      d->qpos[7 + i] = q[i];
      d->qvel[kNumBaseDofs + i] = qd[i];
    }
    mj_forward(m, d);
    for (Leg leg : kAllLegs) {
      const int calf = mj_name2id(m, mjOBJ_BODY, (std::string(legName(leg)) + "_calf").c_str());
      mjtNum velocity[6];  // [angular; linear], world frame
      mj_objectVelocity(m, d, mjOBJ_BODY, calf, velocity, 0);
      const Vec3 analytic = calfAngularVelocityBody(legJoints(q, leg), legJoints(qd, leg));
      ASSERT_LT((analytic - Vec3(velocity)).norm(), 1e-12) << legName(leg) << " trial " << trial;
    }
  }
  mj_deleteData(d);
}

}  // namespace
}  // namespace quietstep::model
