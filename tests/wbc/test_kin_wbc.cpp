// The kinematic WBC pass (joint position and velocity commands) against independent references:
// a plain lexicographic least-squares solve of the same hierarchy, the contact constraint, and
// MuJoCo's kinematics for the small displacement the commands produce.
//
// KinWbcResult carries only the joint part of Δq. With three or more stance feet the base part is
// fixed by the feet staying put (J_c,base has full column rank), so it is recovered by least squares;
// a non-zero residual of that fit means the commands move a stance foot.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <random>
#include <vector>

#include "quietstep/model/robot_model.h"
#include "quietstep/wbc/kin_wbc.h"
#include "quietstep/wbc/wbc_task.h"
#include "support/test_paths.h"
#include "wbc/wbc_test_support.h"

namespace quietstep::wbc {
namespace {

using support::contactsOf;
using support::Level;
using support::lexicographicSolve;
using support::MujocoProbe;
using support::randomState;

constexpr double kPinvTolerance = 1e-3;  // kinematicWbc's default

struct FullMotion {
  Vec18 dq = Vec18::Zero();
  double contact_residual = 0.0;  // |J_c dq| of the best base motion
};

// The base motion that keeps the stance feet fixed given the joints' `joint_motion`.
FullMotion withBaseMotion(const model::RobotModel& model, const ContactSet& contacts, const Vec12& joint_motion) {
  MatX Jc;
  VecX unused;
  contactJacobian(model, contacts, Jc, unused);
  const MatX Jc_base = Jc.leftCols<6>();
  FullMotion m;
  m.dq.tail<12>() = joint_motion;
  m.dq.head<6>() = Jc_base.colPivHouseholderQr().solve(-Jc.rightCols<12>() * joint_motion);
  m.contact_residual = (Jc * m.dq).norm();
  return m;
}

LinearTarget offsetTarget(const Vec3& position, const Vec3& offset, const Vec3& velocity) {
  LinearTarget t;
  t.position_world = position + offset;
  t.velocity_world = velocity;
  return t;
}

// Orientation, position, and a task per swing foot, with the given errors and desired velocities.
std::vector<WbcTask> tasksWithErrors(const model::RobotModel& model, const RobotState& s, const ContactSet& contacts,
                                     const Vec3& rotation_error, const Vec3& position_error, const Vec3& foot_error,
                                     double velocity_scale = 1.0) {
  std::vector<WbcTask> tasks;
  OrientationTarget ori;
  ori.rotation = so3::exp(rotation_error) * s.rotation();
  ori.omega_world = velocity_scale * Vec3(0.05, -0.1, 0.3);
  tasks.push_back(bodyOrientationTask(s, ori, {}));
  tasks.push_back(
      bodyPositionTask(s, offsetTarget(s.position_world, position_error, velocity_scale * Vec3(0.4, 0.1, 0)), {}));
  for (Leg leg : kAllLegs) {
    if (contacts.stance[legIndex(leg)]) continue;
    tasks.push_back(footPositionTask(
        model, leg, offsetTarget(model.footPosition(leg), foot_error, velocity_scale * Vec3(0.8, 0.0, 0.3)), {}));
  }
  return tasks;
}

WbcTask postureTask(const Vec12& error) {
  WbcTask t;
  t.name = "posture";
  t.jacobian = MatX::Zero(kNumJoints, kNumDofs);
  t.jacobian.rightCols<kNumJoints>().setIdentity();
  t.jdot_qdot = VecX::Zero(kNumJoints);
  t.acc_cmd = VecX::Zero(kNumJoints);
  t.pos_error = error;
  t.vel_des = 0.5 * error;
  return t;
}

class KinWbcTest : public ::testing::Test {
 protected:
  model::RobotModel model_{quietstep::test::go1Model()};
  std::mt19937 rng_{353};
};

TEST_F(KinWbcTest, StanceFeetStayAndAFeasibleTaskSetIsMetExactly) {
  // Three stance feet (9 constraints) leave 9 DOF: orientation, position and the RL swing foot.
  const RobotState s = support::trotState();
  const ContactSet contacts = contactsOf({Leg::FR, Leg::FL, Leg::RR});
  model_.update(s);
  const std::vector<WbcTask> tasks =
      tasksWithErrors(model_, s, contacts, Vec3(0.02, -0.03, 0.05), Vec3(0.01, -0.02, 0.015), Vec3(0.04, 0.01, 0.05));
  ASSERT_EQ(tasks.size(), 3u);
  const KinWbcResult r = kinematicWbc(model_, s, contacts, tasks);

  const FullMotion dq = withBaseMotion(model_, contacts, r.q_des - s.q);
  const FullMotion qd = withBaseMotion(model_, contacts, r.qd_des);
  EXPECT_LT(dq.contact_residual, 1e-10) << "a stance foot moves";
  EXPECT_LT(qd.contact_residual, 1e-10) << "a stance foot has a velocity";
  for (const WbcTask& t : tasks) {
    EXPECT_LT((t.jacobian * dq.dq - t.pos_error).norm(), 1e-9) << t.name;
    EXPECT_LT((t.jacobian * qd.dq - t.vel_des).norm(), 1e-9) << t.name;
  }
}

TEST_F(KinWbcTest, LowerPriorityTasksDoNotChangeHigherOnes) {
  const RobotState s = support::trotState();
  const ContactSet contacts = contactsOf({Leg::FR, Leg::FL, Leg::RR});
  model_.update(s);
  const Vec3 rot(0.02, -0.03, 0.05), pos(0.01, -0.02, 0.015);
  const std::vector<WbcTask> tasks = tasksWithErrors(model_, s, contacts, rot, pos, Vec3(0.04, 0.01, 0.05));
  // The swing-foot error made huge, its velocity reversed, and a conflicting posture task appended.
  std::vector<WbcTask> changed = tasksWithErrors(model_, s, contacts, rot, pos, Vec3(-0.5, 0.8, -0.3), -5.0);
  changed[0] = tasks[0];
  changed[1] = tasks[1];
  changed.push_back(postureTask(Vec12::Constant(0.3)));

  const KinWbcResult a = kinematicWbc(model_, s, contacts, tasks);
  const KinWbcResult b = kinematicWbc(model_, s, contacts, changed);
  const FullMotion dq_a = withBaseMotion(model_, contacts, a.q_des - s.q);
  const FullMotion dq_b = withBaseMotion(model_, contacts, b.q_des - s.q);
  const FullMotion qd_a = withBaseMotion(model_, contacts, a.qd_des);
  const FullMotion qd_b = withBaseMotion(model_, contacts, b.qd_des);
  EXPECT_LT(dq_b.contact_residual, 1e-9);
  EXPECT_LT(qd_b.contact_residual, 1e-9);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT((tasks[i].jacobian * (dq_b.dq - dq_a.dq)).norm(), 1e-9) << tasks[i].name;
    EXPECT_LT((tasks[i].jacobian * (qd_b.dq - qd_a.dq)).norm(), 1e-9) << tasks[i].name;
  }
  // The swing foot does follow its new error, so the change above was a real one.
  EXPECT_LT((changed[2].jacobian * dq_b.dq - changed[2].pos_error).norm(), 1e-9);
  EXPECT_GT((b.q_des - a.q_des).norm(), 0.1);
}

TEST_F(KinWbcTest, MatchesTheLexicographicMinimumNormSolution) {
  // The recursion with Moore–Penrose inverses and orthogonal projectors is the classical minimum-norm
  // lexicographic solution, so the whole Δq (hence its joint part) must equal the reference, for
  // positions and for velocities, including levels that only partly fit or not at all.
  for (int trial = 0; trial < 12; ++trial) {
    const RobotState s = randomState(rng_);
    ContactSet contacts;
    for (Leg leg : kAllLegs) contacts.stance[legIndex(leg)] = std::bernoulli_distribution(0.6)(rng_);
    model_.update(s);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    std::vector<WbcTask> tasks = tasksWithErrors(model_, s, contacts, Vec3(u(rng_), u(rng_), u(rng_)),
                                                 Vec3(u(rng_), u(rng_), u(rng_)), Vec3(u(rng_), u(rng_), u(rng_)));
    Vec12 posture_error;
    for (int i = 0; i < kNumJoints; ++i) posture_error[i] = 4.0 * u(rng_);
    // Posture between orientation and position: with any stance foot, position is partly or fully starved.
    tasks.insert(tasks.begin() + 1, postureTask(posture_error));

    MatX Jc;
    VecX unused;
    contactJacobian(model_, contacts, Jc, unused);
    std::vector<Level> pos_levels{{Jc, VecX::Zero(Jc.rows())}}, vel_levels{{Jc, VecX::Zero(Jc.rows())}};
    for (const WbcTask& t : tasks) {
      pos_levels.push_back({t.jacobian, t.pos_error});
      vel_levels.push_back({t.jacobian, t.vel_des});
    }
    const VecX dq_ref = lexicographicSolve(pos_levels, kNumDofs, kPinvTolerance);
    const VecX qd_ref = lexicographicSolve(vel_levels, kNumDofs, kPinvTolerance);

    const KinWbcResult r = kinematicWbc(model_, s, contacts, tasks, kPinvTolerance);
    ASSERT_TRUE(r.q_des.allFinite() && r.qd_des.allFinite());
    EXPECT_LT((r.q_des - s.q - dq_ref.tail<12>()).norm(), 1e-8 * (1.0 + dq_ref.norm()))
        << "trial " << trial << ", " << contacts.count() << " stance feet";
    EXPECT_LT((r.qd_des - qd_ref.tail<12>()).norm(), 1e-8 * (1.0 + qd_ref.norm()))
        << "trial " << trial << ", " << contacts.count() << " stance feet";
  }
}

TEST_F(KinWbcTest, SmallCommandedDisplacementMovesTheTrunkAndNotTheFeet) {
  // Standing on four feet, small trunk errors: applying Δq (with the base motion the feet imply)
  // through MuJoCo's own kinematics moves and turns the trunk by the errors, to second order, while
  // the feet stay within second-order terms too.
  const RobotState s = support::standingState();
  const ContactSet contacts = contactsOf({Leg::FR, Leg::FL, Leg::RR, Leg::RL});
  model_.update(s);
  const Vec3 rot(1e-4, -2e-4, 1.5e-4), pos(2e-4, -1e-4, 3e-4);
  const KinWbcResult r =
      kinematicWbc(model_, s, contacts, tasksWithErrors(model_, s, contacts, rot, pos, Vec3::Zero()));
  const FullMotion dq = withBaseMotion(model_, contacts, r.q_des - s.q);
  ASSERT_LT(dq.contact_residual, 1e-12);

  MujocoProbe probe(model_.mujocoModel());
  probe.setConfiguration(s);
  const Vec3 p0 = probe.trunkPosition();
  const Mat3 R0 = probe.trunkRotation();
  std::array<Vec3, kNumLegs> feet0;
  for (Leg leg : kAllLegs) feet0[legIndex(leg)] = probe.footPosition(leg);
  RobotState moved = probe.integrate(s, dq.dq, 1.0);
  EXPECT_LT((moved.q - r.q_des).norm(), 1e-15);
  probe.setConfiguration(moved);
  const double second_order = 1e-2 * pos.norm();
  EXPECT_LT((probe.trunkPosition() - p0 - pos).norm(), second_order);
  EXPECT_LT((support::rotationVector(probe.trunkRotation() * R0.transpose()) - rot).norm(), second_order);
  for (Leg leg : kAllLegs)
    EXPECT_LT((probe.footPosition(leg) - feet0[legIndex(leg)]).norm(), second_order) << legName(leg);
}

TEST_F(KinWbcTest, NoTasksKeepsTheMeasuredJoints) {
  const RobotState s = randomState(rng_);
  model_.update(s);
  const KinWbcResult r = kinematicWbc(model_, s, contactsOf({Leg::FR, Leg::RL}), {});
  EXPECT_EQ((r.q_des - s.q).norm(), 0.0);
  EXPECT_EQ(r.qd_des.norm(), 0.0);
}

}  // namespace
}  // namespace quietstep::wbc
