// RobotModel against the Go1 facts (docs/references.md [go1-urdf]), finite differences and MuJoCo's own
// forward dynamics.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <random>
#include <string>

#include "quietstep/common/so3.h"
#include "quietstep/model/robot_model.h"
#include "support/test_paths.h"

namespace quietstep::model {
namespace {

Vec12 nominalPose(double thigh, double calf) {
  Vec12 q;
  for (Leg leg : kAllLegs) {
    q[jointIndex(leg, JointRole::Hip)] = 0.0;
    q[jointIndex(leg, JointRole::Thigh)] = thigh;
    q[jointIndex(leg, JointRole::Calf)] = calf;
  }
  return q;
}

// The state's pose into MuJoCo's qpos (free joint: position, w-x-y-z quaternion; then the joints).
void setMujocoPose(const RobotState& s, mjData* d) {
  for (int i = 0; i < 3; ++i) d->qpos[i] = s.position_world[i];
  so3::quatToWxyz(s.orientation, d->qpos + 3);
  for (int i = 0; i < kNumJoints; ++i) d->qpos[7 + i] = s.q[i];
}

RobotState randomState(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RobotState s;
  s.position_world = Vec3(u(rng), u(rng), 0.3 + 0.1 * u(rng));
  s.orientation = Quat(Eigen::AngleAxisd(0.3 * u(rng), Vec3::UnitX()) * Eigen::AngleAxisd(0.3 * u(rng), Vec3::UnitY()) *
                       Eigen::AngleAxisd(3.0 * u(rng), Vec3::UnitZ()));
  s.velocity_world = Vec3(u(rng), u(rng), u(rng));
  s.omega_body = 2.0 * Vec3(u(rng), u(rng), u(rng));
  for (Leg leg : kAllLegs) {
    s.q[jointIndex(leg, JointRole::Hip)] = 0.4 * u(rng);
    s.q[jointIndex(leg, JointRole::Thigh)] = 0.9 + 0.4 * u(rng);
    s.q[jointIndex(leg, JointRole::Calf)] = -1.8 + 0.4 * u(rng);
  }
  for (int i = 0; i < kNumJoints; ++i) s.qd[i] = 3.0 * u(rng);
  return s;
}

// Moves the configuration along generalised velocity `v` for time h (free-joint aware).
RobotState integrate(const RobotState& s, const Vec18& v, double h) {
  RobotState out = s;
  out.position_world += h * v.head<3>();
  out.orientation = Quat(s.rotation() * so3::exp(h * v.segment<3>(3)));
  out.q += h * v.tail<12>();
  return out;
}

Vec18 velocityVector(const RobotState& s) {
  Vec18 v;
  v << s.velocity_world, s.omega_body, s.qd;
  return v;
}

TEST(RobotModel, LoadsAndMatchesGo1Facts) {
  RobotModel model(test::go1Model());
  // URDF-24 with rotors and feet: 13.099 kg (docs/references.md [go1-sdk]).
  EXPECT_NEAR(model.totalMass(), 13.0994, 1e-3);
  for (Leg leg : kAllLegs) {
    const LegGeometry& g = model.legGeometry(leg);
    EXPECT_NEAR(g.hip_body.x(), frontSign(leg) * 0.1881, 1e-9);
    EXPECT_NEAR(g.hip_body.y(), leftSign(leg) * 0.04675, 1e-9);
    EXPECT_NEAR(g.thigh_offset_y, leftSign(leg) * 0.08, 1e-9);
    EXPECT_NEAR(g.thigh_length, 0.213, 1e-9);
    EXPECT_NEAR(g.calf_length, 0.213, 1e-9);
    EXPECT_NEAR(g.foot_radius, 0.02, 1e-9);
  }
  // Joint limits: the intersection table; torque limits 23.7 / 23.7 / 35.55.
  EXPECT_NEAR(model.jointLowerLimits()[jointIndex(Leg::RL, JointRole::Calf)], -2.721, 1e-9);
  EXPECT_NEAR(model.jointUpperLimits()[jointIndex(Leg::FR, JointRole::Thigh)], 2.966, 1e-9);
  EXPECT_NEAR(model.jointUpperLimits()[jointIndex(Leg::FL, JointRole::Hip)], 0.863, 1e-9);
  EXPECT_NEAR(model.torqueLimits()[jointIndex(Leg::RR, JointRole::Hip)], 23.7, 1e-9);
  EXPECT_NEAR(model.torqueLimits()[jointIndex(Leg::RR, JointRole::Calf)], 35.55, 1e-9);
}

TEST(RobotModel, ZeroPoseFootprint) {
  RobotModel model(test::go1Model());
  const auto feet = model.footPositionsBody(Vec12::Zero());
  for (Leg leg : kAllLegs) {
    const Vec3& p = feet[legIndex(leg)];
    EXPECT_NEAR(p.x(), frontSign(leg) * 0.1881, 1e-9) << legName(leg);
    EXPECT_NEAR(p.y(), leftSign(leg) * 0.12675, 1e-9) << legName(leg);
    EXPECT_NEAR(p.z(), -0.426, 1e-9) << legName(leg);
  }
}

TEST(RobotModel, NominalStandingHeight) {
  // MJCF "home" pose (0, 0.9, -1.8): foot exactly under the thigh joint; with r = 0.02
  // the trunk stands 0.2848 m above the ground (the URDF stand pose: 0.285).
  RobotModel model(test::go1Model());
  const auto feet = model.footPositionsBody(nominalPose(0.9, -1.8));
  for (Leg leg : kAllLegs) {
    const Vec3& p = feet[legIndex(leg)];
    EXPECT_NEAR(p.x(), frontSign(leg) * 0.1881, 1e-9);
    const double height = -p.z() + model.legGeometry(leg).foot_radius;
    EXPECT_NEAR(height, 2 * 0.213 * std::cos(0.9) + 0.02, 1e-9);
    EXPECT_NEAR(height, 0.285, 1e-3);
  }
}

TEST(RobotModel, FootJacobianMatchesFiniteDifferences) {
  RobotModel model(test::go1Model());
  std::mt19937 rng(7);
  const double h = 1e-6;
  for (int trial = 0; trial < 5; ++trial) {
    const RobotState s = randomState(rng);
    model.update(s);
    std::array<Mat3x18, kNumLegs> J;
    for (Leg leg : kAllLegs) J[legIndex(leg)] = model.footJacobian(leg);
    for (int i = 0; i < kNumDofs; ++i) {
      const Vec18 e = Vec18::Unit(i);
      model.update(integrate(s, e, h));
      std::array<Vec3, kNumLegs> plus;
      for (Leg leg : kAllLegs) plus[legIndex(leg)] = model.footPosition(leg);
      model.update(integrate(s, e, -h));
      for (Leg leg : kAllLegs) {
        const Vec3 fd = (plus[legIndex(leg)] - model.footPosition(leg)) / (2 * h);
        EXPECT_LT((fd - J[legIndex(leg)].col(i)).norm(), 1e-7) << legName(leg) << " dof " << i;
      }
    }
  }
}

TEST(RobotModel, FootVelocityAndJdotQdotMatchFiniteDifferences) {
  RobotModel model(test::go1Model());
  std::mt19937 rng(11);
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const RobotState s = randomState(rng);
    const Vec18 v = velocityVector(s);
    model.update(s);
    std::array<Vec3, kNumLegs> jdqd, vel;
    for (Leg leg : kAllLegs) {
      jdqd[legIndex(leg)] = model.footJdotQdot(leg);
      vel[legIndex(leg)] = model.footVelocity(leg);
    }
    // Along the motion with q̈ = 0, the foot velocity J(q) q̇ changes at rate J̇ q̇.
    model.update(integrate(s, v, h));
    std::array<Vec3, kNumLegs> p_plus, v_plus;
    for (Leg leg : kAllLegs) {
      p_plus[legIndex(leg)] = model.footPosition(leg);
      v_plus[legIndex(leg)] = model.footVelocity(leg);
    }
    model.update(integrate(s, v, -h));
    for (Leg leg : kAllLegs) {
      const int l = legIndex(leg);
      const Vec3 acc_fd = (v_plus[l] - model.footVelocity(leg)) / (2 * h);
      const Vec3 vel_fd = (p_plus[l] - model.footPosition(leg)) / (2 * h);
      EXPECT_LT((acc_fd - jdqd[l]).norm(), 1e-5 * (1.0 + jdqd[l].norm())) << legName(leg);
      EXPECT_LT((vel_fd - vel[l]).norm(), 1e-6) << legName(leg);
    }
  }
}

TEST(RobotModel, JdotQdotIsZeroAtRest) {
  RobotModel model(test::go1Model());
  RobotState s;
  s.q = nominalPose(0.9, -1.8);
  model.update(s);
  for (Leg leg : kAllLegs) EXPECT_LT(model.footJdotQdot(leg).norm(), 1e-12);
}

TEST(RobotModel, EquationsOfMotionMatchMujocoForwardDynamics) {
  // M q̈ + bias = (applied + passive + constraint) forces, with q̈ from mj_forward on an
  // independent mjData (no contacts: the model has no floor).
  RobotModel model(test::go1Model());
  const mjModel* m = model.mujocoModel();
  mjData* d = mj_makeData(m);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int trial = 0; trial < 10; ++trial) {
    const RobotState s = randomState(rng);
    setMujocoPose(s, d);
    const Vec18 v = velocityVector(s);
    for (int i = 0; i < kNumDofs; ++i) d->qvel[i] = v[i];
    for (int i = 0; i < kNumDofs; ++i) d->qfrc_applied[i] = u(rng);
    mj_forward(m, d);
    model.update(s);
    const Vec18 qacc = Eigen::Map<const Vec18>(d->qacc);
    const Vec18 generalized = Eigen::Map<const Vec18>(d->qfrc_applied) + Eigen::Map<const Vec18>(d->qfrc_passive) +
                              Eigen::Map<const Vec18>(d->qfrc_constraint);
    const Vec18 lhs = model.massMatrix() * qacc + model.biasForces();
    EXPECT_LT((lhs - generalized).norm(), 1e-8 * (1.0 + generalized.norm()));
    EXPECT_LT((model.massMatrixInverse() * model.massMatrix() - Mat18::Identity()).norm(), 1e-9);
  }
  mj_deleteData(d);
}

// A known foot force f: MuJoCo's own mj_applyFT maps it to generalized forces J^T f; the motor
// torques that hold it with the leg at rest are tau = bias - J^T f on the leg's rows. The
// estimate must give f back.
TEST(RobotModel, FootForceFromTorquesRecoversAKnownFootForce) {
  RobotModel model(test::go1Model());
  const mjModel* m = model.mujocoModel();
  mjData* d = mj_makeData(m);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const RobotState s = randomState(rng);
    model.update(s);
    setMujocoPose(s, d);
    mj_forward(m, d);  // the kinematics mj_applyFT's Jacobian reads
    for (Leg leg : kAllLegs) {
      const Vec3 f(20.0 * u(rng), 20.0 * u(rng), 60.0 + 30.0 * u(rng));
      const int calf = mj_name2id(m, mjOBJ_BODY, (std::string(legName(leg)) + "_calf").c_str());
      ASSERT_GE(calf, 0);
      Vec3 point = model.footPosition(leg);
      const Vec3 zero = Vec3::Zero();
      mju_zero(d->qfrc_applied, m->nv);
      mj_applyFT(m, d, f.data(), zero.data(), point.data(), calf, d->qfrc_applied);
      Vec12 tau = Vec12::Zero();
      for (int i = 0; i < 3; ++i) {
        const int dof = 6 + jointIndex(leg, JointRole::Hip) + i;
        tau[jointIndex(leg, JointRole::Hip) + i] = model.biasForces()[dof] - d->qfrc_applied[dof];
      }
      EXPECT_LT((model.footForceFromTorques(leg, tau) - f).norm(), 1e-6 * f.norm()) << legName(leg);
    }
  }
  mj_deleteData(d);
}

TEST(RobotModel, CompositeInertiaGivesTheAngularMomentumOfTheLockedRobot) {
  // Joints locked (q̇ = 0), base spinning: MuJoCo's subtree angular momentum about the
  // COM must equal I_composite * omega_world.
  RobotModel model(test::go1Model());
  const mjModel* m = model.mujocoModel();
  mjData* d = mj_makeData(m);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    RobotState s = randomState(rng);
    s.qd.setZero();
    s.velocity_world.setZero();
    setMujocoPose(s, d);
    mju_zero(d->qvel, m->nv);
    for (int i = 0; i < 3; ++i) d->qvel[3 + i] = s.omega_body[i];
    mj_forward(m, d);
    mj_subtreeVel(m, d);
    model.update(s);
    const int trunk = mj_name2id(m, mjOBJ_BODY, "trunk");
    const Vec3 L(d->subtree_angmom + 3 * trunk);
    EXPECT_LT((model.compositeInertiaWorld() * s.omegaWorld() - L).norm(), 1e-9);
    EXPECT_LT((model.comPosition() - Vec3(d->subtree_com + 3 * trunk)).norm(), 1e-12);
  }
  mj_deleteData(d);
}

TEST(RobotModel, MissingFileGivesClearError) {
  try {
    RobotModel model("/nonexistent/go1.xml");
    FAIL() << "expected ModelError";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/go1.xml"), std::string::npos);
  }
}

}  // namespace
}  // namespace quietstep::model
