// WBIC against independent references: the Moore–Penrose conditions and Eigen's complete
// orthogonal decomposition for the pseudo-inverse; the defining identities of the dynamically
// consistent inverse; MuJoCo's forward dynamics for the torques and forces; the closed-form
// minimum of the equality-constrained relaxation QP; and a plain lexicographic least-squares
// solve of the task hierarchy for the priority cascade.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "quietstep/common/so3.h"
#include "quietstep/model/robot_model.h"
#include "quietstep/wbc/wbc_task.h"
#include "quietstep/wbc/wbic.h"
#include "support/test_paths.h"
#include "wbc/wbc_test_support.h"

namespace quietstep::wbc {
namespace {

const double kMu = ContactSet{}.friction_coefficient;  // the pyramid the WBIC enforces

using support::contactsOf;
using support::feasibleForces;
using support::Level;
using support::lexicographicSolve;
using support::randomState;
using support::velocityVector;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

MatX randomMatrix(int rows, int cols, std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  MatX m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = normal(rng);
  return m;
}

// A random 2-, 3- or 4-foot stance.
ContactSet randomContacts(std::mt19937& rng) {
  std::array<Leg, kNumLegs> legs = kAllLegs;
  std::shuffle(legs.begin(), legs.end(), rng);
  const int n = std::uniform_int_distribution<int>(2, 4)(rng);
  ContactSet c;
  for (int i = 0; i < n; ++i) c.stance[legIndex(legs[i])] = true;
  return c;
}

// The controller's task list (locomotion_controller.cpp) with its default gains: trunk orientation,
// trunk position, then one task per swing foot. Targets sit off the current state so that every
// command is non-zero; `command_scale` scales the offsets and target rates (1: a brisk gait, whose
// trunk acceleration needs more than the friction cone gives on the feet; 0.1: gentle).
std::vector<WbcTask> controllerTasks(const model::RobotModel& model, const RobotState& s, const ContactSet& contacts,
                                     double command_scale = 1.0) {
  const double k = command_scale;
  std::vector<WbcTask> tasks;
  OrientationTarget ori;
  ori.rotation = so3::rotationZ(so3::rollPitchYaw(s.rotation()).z() + 0.05 * k);
  ori.omega_world = Vec3(0.0, 0.0, 0.2 * k);
  tasks.push_back(bodyOrientationTask(s, ori, {Vec3::Constant(100), Vec3::Constant(10)}));
  LinearTarget pos;
  pos.position_world = s.position_world + k * Vec3(0.02, -0.01, 0.01);
  pos.velocity_world = k * Vec3(0.5, 0.0, 0.0);
  tasks.push_back(bodyPositionTask(s, pos, {Vec3::Constant(100), Vec3::Constant(10)}));
  for (Leg leg : kAllLegs) {
    if (contacts.stance[legIndex(leg)]) continue;
    LinearTarget foot;
    foot.position_world = model.footPosition(leg) + k * Vec3(0.03, 0.0, 0.04);
    foot.velocity_world = k * Vec3(1.0, 0.0, 0.5);
    foot.acceleration_world = k * Vec3(0.0, 0.0, -2.0);
    tasks.push_back(footPositionTask(model, leg, foot, {Vec3::Constant(500), Vec3::Constant(10)}));
  }
  return tasks;
}

Vec18 contactGeneralisedForce(const model::RobotModel& model, const Vec12& forces_world) {
  Vec18 f = Vec18::Zero();
  for (Leg leg : kAllLegs) f += model.footJacobian(leg).transpose() * forces_world.segment<3>(footBlock(leg));
  return f;
}

// MuJoCo's forward dynamics with only gravity, the applied generalised force and the inertia (no
// passive damping, no joint friction loss or limits: RobotModel's bias has none of them).
class ForwardDynamics {
 public:
  explicit ForwardDynamics(const mjModel* m) : m_(mj_copyModel(nullptr, m)), d_(mj_makeData(m_)) {
    m_->opt.disableflags |= mjDSBL_CONSTRAINT | mjDSBL_PASSIVE;
  }
  ~ForwardDynamics() {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }
  ForwardDynamics(const ForwardDynamics&) = delete;
  ForwardDynamics& operator=(const ForwardDynamics&) = delete;

  Vec18 acceleration(const RobotState& s, const Vec18& generalised_force) {
    for (int i = 0; i < 3; ++i) d_->qpos[i] = s.position_world[i];
    so3::quatToWxyz(s.orientation.normalized(), d_->qpos + 3);
    for (int i = 0; i < kNumJoints; ++i) d_->qpos[7 + i] = s.q[i];
    Eigen::Map<Vec18>(d_->qvel) = velocityVector(s);
    mju_zero(d_->ctrl, m_->nu);
    Eigen::Map<Vec18>(d_->qfrc_applied) = generalised_force;
    mj_forward(m_, d_);
    return Eigen::Map<const Vec18>(d_->qacc);
  }

 private:
  mjModel* m_;
  mjData* d_;
};

// Everything the solution must satisfy, checked on its own: the full 18-row equations of motion
// with unactuated base rows, MuJoCo's forward dynamics giving back result.qdd, the friction pyramid
// and normal-force bound, zero swing-foot forces, and the relaxation touching only the base rows.
void expectPhysicallyConsistent(const model::RobotModel& model, ForwardDynamics& dynamics, const RobotState& s,
                                const ContactSet& contacts, const WbicSettings& params, const WbicResult& r) {
  ASSERT_EQ(r.status, qp::QpStatus::kSolved);
  ASSERT_TRUE(r.tau.allFinite() && r.qdd.allFinite() && r.forces_world.allFinite());
  Vec18 actuation = Vec18::Zero();
  actuation.tail<12>() = r.tau;
  const Vec18 generalised = actuation + contactGeneralisedForce(model, r.forces_world);
  const Vec18 lhs = model.massMatrix() * r.qdd + model.biasForces();
  const double scale = 1.0 + (model.massMatrix() * r.qdd).norm() + model.biasForces().norm();
  EXPECT_LT((lhs - generalised).norm(), 1e-8 * scale) << "residual " << (lhs - generalised).transpose();
  EXPECT_LT((lhs - generalised).head<6>().norm(), 1e-8 * scale) << "the base must be unactuated";

  const Vec18 qacc = dynamics.acceleration(s, generalised);
  EXPECT_LT((qacc - r.qdd).norm(), 1e-7 * (1.0 + r.qdd.norm()))
      << "MuJoCo qacc " << qacc.transpose() << "\n qdd " << r.qdd.transpose();

  const double mu = kMu;
  const double tol = 1e-7 * (1.0 + params.max_normal_force);
  for (Leg leg : kAllLegs) {
    const Vec3 f = r.forces_world.segment<3>(footBlock(leg));
    if (!contacts.stance[legIndex(leg)]) {
      EXPECT_EQ(f.norm(), 0.0) << legName(leg) << " swings";
      continue;
    }
    EXPECT_GE(f.z(), -tol) << legName(leg);
    EXPECT_LE(f.z(), params.max_normal_force + tol) << legName(leg);
    EXPECT_LE(std::abs(f.x()), mu * f.z() + tol) << legName(leg) << " f = " << f.transpose();
    EXPECT_LE(std::abs(f.y()), mu * f.z() + tol) << legName(leg) << " f = " << f.transpose();
  }
  EXPECT_LT((r.qdd.tail<12>() - r.qdd_tasks.tail<12>()).norm(), 1e-12) << "δ_fb relaxes only the base";
}

// The relaxation QP of WBIC written out independently: min δᵀQδ subject to the six base rows of
// A (q̈_tasks + [δ_fb; 0]) + b = J_c,fbᵀ (f_mpc + δ_f), δ = [δ_fb; δ_f]. With no inequality active its
// minimiser is δ = Q⁻¹Cᵀ(C Q⁻¹ Cᵀ)⁻¹ d.
struct RelaxationReference {
  VecX delta_fb, delta_f;
};
RelaxationReference closedFormRelaxation(const model::RobotModel& model, const ContactSet& contacts,
                                         const Vec18& qdd_tasks, const Vec12& f_mpc, const WbicSettings& params) {
  const int nc = contacts.count();
  MatX C(6, 6 + 3 * nc);
  VecX f(3 * nc);
  C.leftCols<6>() = model.massMatrix().topLeftCorner<6, 6>();
  int k = 0;
  for (Leg leg : kAllLegs) {
    if (!contacts.stance[legIndex(leg)]) continue;
    C.middleCols<3>(6 + 3 * k) = -model.footJacobian(leg).leftCols<6>().transpose();
    f.segment<3>(3 * k) = f_mpc.segment<3>(footBlock(leg));
    ++k;
  }
  const VecX d = -C.rightCols(3 * nc) * f - model.massMatrix().topRows<6>() * qdd_tasks - model.biasForces().head<6>();
  VecX q_inv(6 + 3 * nc);
  q_inv.head<6>().setConstant(1.0 / params.floating_base_weight);
  q_inv.tail(3 * nc).setConstant(1.0 / params.reaction_force_weight);
  const MatX CQC = C * q_inv.asDiagonal() * C.transpose();
  const VecX delta = q_inv.asDiagonal() * C.transpose() * CQC.ldlt().solve(d);
  return {delta.head<6>(), delta.tail(3 * nc)};
}

// δ_f of a result, stacked over the stance feet in leg order.
VecX forceRelaxation(const ContactSet& contacts, const WbicResult& r, const Vec12& f_mpc) {
  VecX d(3 * contacts.count());
  int k = 0;
  for (Leg leg : kAllLegs) {
    if (!contacts.stance[legIndex(leg)]) continue;
    d.segment<3>(3 * k++) = (r.forces_world - f_mpc).segment<3>(footBlock(leg));
  }
  return d;
}

// True when the forces are inside the pyramid with a margin: no inequality of the QP is active.
bool strictlyInsidePyramid(const Vec12& forces, const ContactSet& contacts, const WbicSettings& p, double margin) {
  for (Leg leg : kAllLegs) {
    if (!contacts.stance[legIndex(leg)]) continue;
    const Vec3 f = forces.segment<3>(footBlock(leg));
    const double mu = kMu;
    if (f.z() < margin || f.z() > p.max_normal_force - margin) return false;
    if (mu * f.z() - std::abs(f.x()) < margin || mu * f.z() - std::abs(f.y()) < margin) return false;
  }
  return true;
}

class WbicTest : public ::testing::Test {
 protected:
  model::RobotModel model_{quietstep::test::go1Model()};
  ForwardDynamics dynamics_{model_.mujocoModel()};
  std::mt19937 rng_{1909};
};

// ---------------------------------------------------------------------------------------------------
// Pseudo-inverses.

TEST_F(WbicTest, PseudoInverseSatisfiesTheMoorePenroseConditions) {
  struct Shape {
    int rows, cols, rank;
  };
  for (const Shape& sh :
       {Shape{6, 18, 4}, Shape{18, 6, 3}, Shape{12, 12, 7}, Shape{9, 18, 9}, Shape{1, 7, 1}, Shape{5, 5, 5}}) {
    for (int trial = 0; trial < 3; ++trial) {
      // Rank r by construction: a product through an r-dimensional space.
      const MatX M = randomMatrix(sh.rows, sh.rank, rng_) * randomMatrix(sh.rank, sh.cols, rng_);
      const MatX X = pseudoInverse(M, 1e-9);
      ASSERT_EQ(X.rows(), sh.cols);
      ASSERT_EQ(X.cols(), sh.rows);
      const double s = M.norm() * X.norm();
      EXPECT_LT((M * X * M - M).norm(), 1e-10 * s * M.norm()) << sh.rows << "x" << sh.cols << " rank " << sh.rank;
      EXPECT_LT((X * M * X - X).norm(), 1e-10 * s * X.norm());
      EXPECT_LT(((M * X).transpose() - M * X).norm(), 1e-10 * s);
      EXPECT_LT(((X * M).transpose() - X * M).norm(), 1e-10 * s);
      // The pseudo-inverse is unique, so a different algorithm must give the same matrix.
      Eigen::CompleteOrthogonalDecomposition<MatX> cod(M);
      cod.setThreshold(1e-9);
      EXPECT_LT((X - cod.pseudoInverse()).norm(), 1e-8 * X.norm());
    }
  }
}

TEST_F(WbicTest, PseudoInverseDropsSingularValuesBelowTheRelativeTolerance) {
  // M = U diag(2, 1e-3, 1e-9) Vᵀ with orthonormal U, V: at tolerance 1e-6 the last value is rank noise.
  const MatX U = randomMatrix(5, 3, rng_).householderQr().householderQ() * MatX::Identity(5, 3);
  const MatX V = randomMatrix(4, 3, rng_).householderQr().householderQ() * MatX::Identity(4, 3);
  const Vec3 sigma(2.0, 1e-3, 1e-9);
  const MatX M = U * sigma.asDiagonal() * V.transpose();
  const MatX expected = V * Vec3(0.5, 1e3, 0.0).asDiagonal() * U.transpose();
  EXPECT_LT((pseudoInverse(M, 1e-6) - expected).norm(), 1e-6);
  // The tolerance is relative: the same matrix scaled by 1e6 keeps the same rank.
  EXPECT_LT((pseudoInverse(1e6 * M, 1e-6) - 1e-6 * expected).norm(), 1e-12);
}

TEST_F(WbicTest, PseudoInverseOfEmptyAndZeroMatrices) {
  EXPECT_EQ(pseudoInverse(MatX(0, 18), 1e-6).rows(), 18);
  EXPECT_EQ(pseudoInverse(MatX(0, 18), 1e-6).cols(), 0);
  const MatX Z = pseudoInverse(MatX::Zero(3, 18), 1e-6);
  ASSERT_EQ(Z.rows(), 18);
  ASSERT_EQ(Z.cols(), 3);
  EXPECT_EQ(Z.norm(), 0.0);
}

TEST_F(WbicTest, DynamicallyConsistentInverseIsTheInertiaWeightedRightInverse) {
  for (int trial = 0; trial < 6; ++trial) {
    const RobotState s = randomState(rng_);
    model_.update(s);
    const MatX A = model_.massMatrix();
    const MatX A_inv = model_.massMatrixInverse();
    // Full row rank: three feet and the trunk orientation (12 x 18).
    MatX J(12, kNumDofs);
    J << model_.footJacobian(Leg::FR), model_.footJacobian(Leg::FL), model_.footJacobian(Leg::RL),
        bodyOrientationTask(s, {}, {}).jacobian;
    const MatX J_bar = dynamicallyConsistentInverse(J, A_inv, 1e-9);
    ASSERT_EQ(J_bar.rows(), kNumDofs);
    ASSERT_EQ(J_bar.cols(), 12);
    EXPECT_LT((J * J_bar - MatX::Identity(12, 12)).norm(), 1e-9);
    // A J̄ = Jᵀ (J A⁻¹ Jᵀ)⁻¹, with the task-space inertia inverted by an independent factorisation
    // and A⁻¹ from the mass matrix itself.
    const MatX A_inv_ref = A.ldlt().solve(MatX::Identity(kNumDofs, kNumDofs));
    const MatX Lambda_inv = J * A_inv_ref * J.transpose();
    const MatX expected = J.transpose() * Lambda_inv.ldlt().solve(MatX::Identity(12, 12));
    EXPECT_LT((A * J_bar - expected).norm(), 1e-8 * expected.norm());
    // Dynamic consistency: a generalised force in the null space, Nᵀ τ, causes no task acceleration.
    const MatX N = MatX::Identity(kNumDofs, kNumDofs) - J_bar * J;
    EXPECT_LT((J * A_inv * N.transpose()).norm(), 1e-9 * (J * A_inv).norm());
  }
}

TEST_F(WbicTest, DynamicallyConsistentInverseOfRankDeficientJacobian) {
  const RobotState s = randomState(rng_);
  model_.update(s);
  const MatX A_inv = model_.massMatrixInverse();
  // The FR foot twice plus the sum of the two: 9 rows of rank 6.
  MatX J(9, kNumDofs);
  J << model_.footJacobian(Leg::FR), model_.footJacobian(Leg::RL),
      model_.footJacobian(Leg::FR) + model_.footJacobian(Leg::RL);
  const MatX J_bar = dynamicallyConsistentInverse(J, A_inv, 1e-9);
  EXPECT_LT((J * J_bar * J - J).norm(), 1e-9 * J.norm());
  const MatX N = MatX::Identity(kNumDofs, kNumDofs) - J_bar * J;
  EXPECT_LT((J * N).norm(), 1e-9 * J.norm());
  EXPECT_LT((J * A_inv * N.transpose()).norm(), 1e-9 * (J * A_inv).norm());
}

TEST_F(WbicTest, ContactJacobianStacksTheStanceFeetInLegOrder) {
  const RobotState s = randomState(rng_);
  model_.update(s);
  const ContactSet contacts = contactsOf({Leg::RL, Leg::FL, Leg::RR});
  MatX Jc;
  VecX bias;
  contactJacobian(model_, contacts, Jc, bias);
  ASSERT_EQ(Jc.rows(), 9);
  ASSERT_EQ(Jc.cols(), kNumDofs);
  ASSERT_EQ(bias.size(), 9);
  int k = 0;
  for (Leg leg : {Leg::FL, Leg::RR, Leg::RL}) {
    EXPECT_EQ((Jc.middleRows<3>(3 * k) - model_.footJacobian(leg)).norm(), 0.0) << legName(leg);
    EXPECT_EQ((bias.segment<3>(3 * k) - model_.footJdotQdot(leg)).norm(), 0.0) << legName(leg);
    ++k;
  }
  contactJacobian(model_, ContactSet{}, Jc, bias);
  EXPECT_EQ(Jc.rows(), 0);
  EXPECT_EQ(bias.size(), 0);
}

// ---------------------------------------------------------------------------------------------------
// Torques, forces and the equations of motion.

TEST_F(WbicTest, TorquesAndForcesSatisfyTheFloatingBaseEquationsOfMotion) {
  const WbicSettings params;
  Wbic wbic(params);
  for (int trial = 0; trial < 20; ++trial) {
    const RobotState s = randomState(rng_);
    const ContactSet contacts = randomContacts(rng_);
    model_.update(s);
    const Vec12 f_mpc = feasibleForces(rng_, contacts, kMu, params.max_normal_force);
    const WbicResult r = wbic.solve(model_, contacts, controllerTasks(model_, s, contacts), f_mpc);
    SCOPED_TRACE("trial " + std::to_string(trial) + ", " + std::to_string(contacts.count()) + " stance feet");
    expectPhysicallyConsistent(model_, dynamics_, s, contacts, params, r);
    // The torques are not trivially zero (the check above would pass on a do-nothing answer otherwise).
    EXPECT_GT(r.tau.norm(), 1.0);
  }
}

TEST_F(WbicTest, RepresentativeTrotAndStandStatesAreConsistent) {
  const WbicSettings params;
  Wbic wbic(params);
  struct Case {
    RobotState state;
    ContactSet contacts;
  };
  for (const Case& c : {Case{support::trotState(), contactsOf({Leg::FR, Leg::RL})},
                        Case{support::standingState(), contactsOf({Leg::FR, Leg::FL, Leg::RR, Leg::RL})}}) {
    model_.update(c.state);
    // Weight shared by the stance feet, as the MPC would roughly plan it.
    Vec12 f_mpc = Vec12::Zero();
    for (Leg leg : kAllLegs)
      if (c.contacts.stance[legIndex(leg)])
        f_mpc.segment<3>(footBlock(leg)) = Vec3(0.0, 0.0, model_.totalMass() * 9.81 / c.contacts.count());
    const WbicResult r = wbic.solve(model_, c.contacts, controllerTasks(model_, c.state, c.contacts), f_mpc);
    SCOPED_TRACE(std::to_string(c.contacts.count()) + " stance feet");
    expectPhysicallyConsistent(model_, dynamics_, c.state, c.contacts, params, r);
    // Torques of a 13 kg robot standing or trotting: within the Go1's limits.
    EXPECT_LT(r.tau.cwiseAbs().maxCoeff(), 35.55) << r.tau.transpose();
  }
}

TEST_F(WbicTest, ForcesOutsideThePyramidAreBroughtBackIntoIt) {
  WbicSettings params;
  params.max_normal_force = 150.0;
  Wbic wbic(params);
  const RobotState s = support::standingState();
  const ContactSet contacts = contactsOf({Leg::FR, Leg::FL, Leg::RR, Leg::RL});
  model_.update(s);
  Vec12 f_mpc;
  f_mpc << 40, 0, 20,  // FR: |f_x| = 2 f_z, far outside the cone
      0, 0, 400,       // FL: above f_max
      0, 0, -30,       // RR: pulling on the ground
      -5, 30, 60;      // RL: |f_y| > mu f_z
  const WbicResult r = wbic.solve(model_, contacts, controllerTasks(model_, s, contacts), f_mpc);
  expectPhysicallyConsistent(model_, dynamics_, s, contacts, params, r);
  // Each foot's violated constraint ends up active.
  EXPECT_NEAR(r.forces_world[footBlock(Leg::FR)], kMu * r.forces_world[footBlock(Leg::FR) + 2], 1e-6);
  EXPECT_NEAR(r.forces_world[footBlock(Leg::FL) + 2], params.max_normal_force, 1e-6);
}

TEST_F(WbicTest, FlightPhaseHasNoForcesAndAFreeFallingBase) {
  // No stance foot: no force variables and no inequalities; δ_fb makes the base obey its own dynamics.
  const WbicSettings params;
  Wbic wbic(params);
  const RobotState s = randomState(rng_);
  model_.update(s);
  const ContactSet none;
  const WbicResult r = wbic.solve(model_, none, controllerTasks(model_, s, none), Vec12::Constant(50.0));
  expectPhysicallyConsistent(model_, dynamics_, s, none, params, r);
  EXPECT_EQ(r.forces_world.norm(), 0.0);
}

// ---------------------------------------------------------------------------------------------------
// The relaxation QP.

TEST_F(WbicTest, ConsistentMpcForcesNeedNoRelaxation) {
  // When f_mpc already satisfies the base rows for the cascade's q̈, δ = 0 is optimal.
  const WbicSettings params;
  Wbic wbic(params);
  struct Case {
    RobotState state;
    ContactSet contacts;
  };
  // Three or four feet: their forces span all six base wrenches (two feet cannot make a moment about
  // the line through them, so a consistent f need not exist there). For the tripod the thighs swing
  // the feet 6 cm back, which puts the COM well inside the FR-FL-RL triangle.
  RobotState tripod = support::standingState();
  for (Leg leg : kAllLegs) tripod.q[jointIndex(leg, JointRole::Thigh)] = 1.0;
  for (const Case& c : {Case{support::standingState(), contactsOf({Leg::FR, Leg::FL, Leg::RR, Leg::RL})},
                        Case{tripod, contactsOf({Leg::FR, Leg::FL, Leg::RL})}}) {
    model_.update(c.state);
    // Gentle commands: the forces they need fit in the friction cone.
    const std::vector<WbcTask> tasks = controllerTasks(model_, c.state, c.contacts, 0.1);
    const Vec18 qdd_tasks = wbic.solve(model_, c.contacts, tasks, Vec12::Zero()).qdd_tasks;
    // Forces closest to an even weight split that satisfy A_fb q̈ + b_fb = J_c,fbᵀ f.
    MatX JcT_fb(6, 3 * c.contacts.count());
    VecX f_guess(3 * c.contacts.count());
    int k = 0;
    for (Leg leg : kAllLegs) {
      if (!c.contacts.stance[legIndex(leg)]) continue;
      JcT_fb.middleCols<3>(3 * k) = model_.footJacobian(leg).leftCols<6>().transpose();
      f_guess.segment<3>(3 * k++) = Vec3(0, 0, model_.totalMass() * 9.81 / c.contacts.count());
    }
    const VecX rhs = model_.massMatrix().topRows<6>() * qdd_tasks + model_.biasForces().head<6>();
    const VecX f = f_guess + pseudoInverse(JcT_fb, 1e-12) * (rhs - JcT_fb * f_guess);
    ASSERT_LT((JcT_fb * f - rhs).norm(), 1e-9 * rhs.norm());
    Vec12 f_mpc = Vec12::Zero();
    k = 0;
    for (Leg leg : kAllLegs)
      if (c.contacts.stance[legIndex(leg)]) f_mpc.segment<3>(footBlock(leg)) = f.segment<3>(3 * k++);
    ASSERT_TRUE(strictlyInsidePyramid(f_mpc, c.contacts, params, 1.0)) << f_mpc.transpose();

    const WbicResult r = wbic.solve(model_, c.contacts, tasks, f_mpc);
    ASSERT_EQ(r.status, qp::QpStatus::kSolved);
    EXPECT_LT((r.forces_world - f_mpc).norm(), 1e-8 * f_mpc.norm()) << (r.forces_world - f_mpc).transpose();
    EXPECT_LT((r.qdd - r.qdd_tasks).norm(), 1e-8 * (1.0 + r.qdd.norm()));
    expectPhysicallyConsistent(model_, dynamics_, c.state, c.contacts, params, r);
  }
}

TEST_F(WbicTest, RelaxationIsTheMinimumOfTheEqualityConstrainedQp) {
  // Whenever no inequality is active the QP's answer must be the closed-form minimiser of the
  // weighted cost under the six base equations. Several weightings, so that swapping Q1 and Q2 or
  // dropping a factor would show up.
  struct Weights {
    double fb, f;
  };
  int compared = 0;
  for (const Weights& w : {Weights{0.1, 1.0}, Weights{1.0, 0.01}, Weights{5.0, 5.0}}) {
    WbicSettings params;
    params.floating_base_weight = w.fb;
    params.reaction_force_weight = w.f;
    Wbic wbic(params);
    for (int trial = 0; trial < 10; ++trial) {
      const RobotState s = randomState(rng_);
      const ContactSet contacts = randomContacts(rng_);
      model_.update(s);
      const std::vector<WbcTask> tasks = controllerTasks(model_, s, contacts);
      const Vec12 f_mpc = feasibleForces(rng_, contacts, kMu, params.max_normal_force);
      const WbicResult r = wbic.solve(model_, contacts, tasks, f_mpc);
      ASSERT_EQ(r.status, qp::QpStatus::kSolved);
      const RelaxationReference ref = closedFormRelaxation(model_, contacts, r.qdd_tasks, f_mpc, params);
      Vec12 f_ref = f_mpc;
      int k = 0;
      for (Leg leg : kAllLegs)
        if (contacts.stance[legIndex(leg)]) f_ref.segment<3>(footBlock(leg)) += ref.delta_f.segment<3>(3 * k++);
      if (!strictlyInsidePyramid(f_ref, contacts, params, 1e-3)) continue;  // an inequality would be active
      ++compared;
      const VecX delta_fb = r.qdd.head<6>() - r.qdd_tasks.head<6>();
      const VecX delta_f = forceRelaxation(contacts, r, f_mpc);
      EXPECT_LT((delta_fb - ref.delta_fb).norm(), 1e-8 * (1.0 + ref.delta_fb.norm())) << "trial " << trial;
      EXPECT_LT((delta_f - ref.delta_f).norm(), 1e-8 * (1.0 + ref.delta_f.norm())) << "trial " << trial;
    }
  }
  // Most random cases stay inside the pyramid; make sure the comparison actually ran.
  EXPECT_GE(compared, 10);
}

TEST_F(WbicTest, ReactionForceWeightMovesTheRelaxationIntoTheFloatingBase) {
  const RobotState s = support::standingState();
  const ContactSet contacts = contactsOf({Leg::FR, Leg::FL, Leg::RR, Leg::RL});
  model_.update(s);
  // Gentle commands, so that no friction constraint becomes active and the weights alone decide.
  const std::vector<WbcTask> tasks = controllerTasks(model_, s, contacts, 0.1);
  // The MPC plans only 70% of the weight: something must give.
  Vec12 f_mpc = Vec12::Zero();
  for (Leg leg : kAllLegs) f_mpc.segment<3>(footBlock(leg)) = Vec3(0, 0, 0.7 * model_.totalMass() * 9.81 / 4);

  double previous_f = std::numeric_limits<double>::infinity(), previous_fb = 0.0;
  VecX delta_fb_stiff;
  for (double weight : {0.01, 0.1, 1.0, 10.0, 1e2, 1e6}) {
    WbicSettings params;
    params.reaction_force_weight = weight;
    Wbic wbic(params);
    const WbicResult r = wbic.solve(model_, contacts, tasks, f_mpc);
    ASSERT_EQ(r.status, qp::QpStatus::kSolved);
    expectPhysicallyConsistent(model_, dynamics_, s, contacts, params, r);
    const double df = forceRelaxation(contacts, r, f_mpc).norm();
    const double dfb = (r.qdd - r.qdd_tasks).head<6>().norm();
    EXPECT_LT(df, previous_f) << "weight " << weight;
    EXPECT_GT(dfb, previous_fb) << "weight " << weight;
    previous_f = df;
    previous_fb = dfb;
    delta_fb_stiff = (r.qdd - r.qdd_tasks).head<6>();
  }
  // With forces effectively frozen, δ_fb alone satisfies the base rows: A_fb,fb δ_fb = d.
  const RelaxationReference frozen = [&] {
    WbicSettings p;
    p.reaction_force_weight = 1e12;
    return closedFormRelaxation(model_, contacts, Wbic(p).solve(model_, contacts, tasks, f_mpc).qdd_tasks, f_mpc, p);
  }();
  EXPECT_LT((delta_fb_stiff - frozen.delta_fb).norm(), 1e-3 * frozen.delta_fb.norm());
  EXPECT_GT(frozen.delta_fb.norm(), 0.5);  // about 30% of g on the vertical axis

  // The other way round: a stiff floating base puts the whole correction into the forces, and with four
  // feet (J_c,fbᵀ of rank 6) it can: δ_fb -> 0 and the weight is carried.
  WbicSettings params;
  params.floating_base_weight = 1e6;
  Wbic wbic(params);
  const WbicResult r = wbic.solve(model_, contacts, tasks, f_mpc);
  ASSERT_EQ(r.status, qp::QpStatus::kSolved);
  EXPECT_LT((r.qdd - r.qdd_tasks).head<6>().norm(), 1e-3);
  double total_fz = 0.0;
  for (Leg leg : kAllLegs) total_fz += r.forces_world[footBlock(leg) + 2];
  EXPECT_GT(total_fz, 0.95 * model_.totalMass() * 9.81);
}

// ---------------------------------------------------------------------------------------------------
// Task priorities.

// Task-space acceleration J q̈ + J̇ q̇ of a task.
VecX taskAcceleration(const WbcTask& t, const Vec18& qdd) { return t.jacobian * qdd + t.jdot_qdot; }

VecX contactAcceleration(const model::RobotModel& model, const ContactSet& contacts, const Vec18& qdd) {
  MatX Jc;
  VecX bias;
  contactJacobian(model, contacts, Jc, bias);
  return Jc * qdd + bias;
}

TEST_F(WbicTest, CascadeKeepsStanceFeetStillAndMeetsAFeasibleTaskSet) {
  // Trot: 2 stance feet (6 constraints) leave 12 DOF, exactly what orientation, position and the two
  // swing feet ask for, so every task must be met exactly.
  Wbic wbic;
  const RobotState s = support::trotState();
  const ContactSet contacts = contactsOf({Leg::FR, Leg::RL});
  model_.update(s);
  const std::vector<WbcTask> tasks = controllerTasks(model_, s, contacts);
  ASSERT_EQ(tasks.size(), 4u);
  const WbicResult r = wbic.solve(model_, contacts, tasks, Vec12::Zero());
  const double scale = 1.0 + r.qdd_tasks.norm();
  EXPECT_LT(contactAcceleration(model_, contacts, r.qdd_tasks).norm(), 1e-8 * scale);
  for (const WbcTask& t : tasks) {
    EXPECT_LT((taskAcceleration(t, r.qdd_tasks) - t.acc_cmd).norm(), 1e-8 * scale)
        << t.name << ": " << taskAcceleration(t, r.qdd_tasks).transpose() << " vs " << t.acc_cmd.transpose();
  }
}

TEST_F(WbicTest, FeasibleCascadeGivesTheInertiaWeightedMinimumNormAcceleration) {
  // The task accelerations alone do not depend on the metric of the null spaces; q̈ itself does. With
  // a feasible, under-determined set (2 stance feet, orientation and position: 12 of 18 rows) the
  // dynamically consistent cascade must return the q̈ of least kinetic-energy norm q̈ᵀAq̈ among
  // those meeting all rows: q̈ = A⁻¹Cᵀ(C A⁻¹ Cᵀ)⁻¹ d.
  Wbic wbic;
  for (int trial = 0; trial < 5; ++trial) {
    const RobotState s = randomState(rng_);
    const ContactSet contacts = contactsOf({Leg::FL, Leg::RR});
    model_.update(s);
    std::vector<WbcTask> tasks = controllerTasks(model_, s, contacts);
    tasks.resize(2);  // orientation and position only
    MatX Jc;
    VecX jc_bias;
    contactJacobian(model_, contacts, Jc, jc_bias);
    MatX C(12, kNumDofs);
    VecX d(12);
    C << Jc, tasks[0].jacobian, tasks[1].jacobian;
    d << -jc_bias, tasks[0].acc_cmd - tasks[0].jdot_qdot, tasks[1].acc_cmd - tasks[1].jdot_qdot;
    const MatX A_inv = model_.massMatrix().ldlt().solve(MatX::Identity(kNumDofs, kNumDofs));
    const VecX expected = A_inv * C.transpose() * (C * A_inv * C.transpose()).ldlt().solve(d);
    const Vec18 qdd = wbic.solve(model_, contacts, tasks, Vec12::Zero()).qdd_tasks;
    EXPECT_LT((qdd - expected).norm(), 1e-8 * (1.0 + expected.norm())) << "trial " << trial;
  }
}

TEST_F(WbicTest, LowerPriorityTasksNeverDisturbHigherOnes) {
  Wbic wbic;
  const RobotState s = support::trotState();
  const ContactSet contacts = contactsOf({Leg::FR, Leg::RL});
  model_.update(s);
  const std::vector<WbcTask> base = controllerTasks(model_, s, contacts);
  const Vec18 qdd = wbic.solve(model_, contacts, base, Vec12::Zero()).qdd_tasks;

  // Swing-foot commands changed wildly (targets a metre off, stiff gains): orientation, position and
  // the contact constraint see nothing of it.
  std::vector<WbcTask> wild = base;
  for (std::size_t i = 2; i < wild.size(); ++i) wild[i].acc_cmd = 1e3 * Vec3(1.0, -2.0, 3.0) * (i % 2 ? 1.0 : -1.0);
  // ... and, below everything, a joint-posture task that conflicts with all of the above (no DOF left).
  WbcTask posture;
  posture.name = "posture";
  posture.jacobian = MatX::Zero(kNumJoints, kNumDofs);
  posture.jacobian.rightCols<kNumJoints>().setIdentity();
  posture.jdot_qdot = VecX::Zero(kNumJoints);
  posture.acc_cmd = 50.0 * VecX::Ones(kNumJoints);
  wild.push_back(posture);
  const Vec18 qdd_wild = wbic.solve(model_, contacts, wild, Vec12::Zero()).qdd_tasks;

  const double scale = 1.0 + qdd.norm();
  EXPECT_LT(contactAcceleration(model_, contacts, qdd_wild).norm(), 1e-8 * (1.0 + qdd_wild.norm()));
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT((taskAcceleration(base[i], qdd_wild) - taskAcceleration(base[i], qdd)).norm(), 1e-8 * scale)
        << base[i].name;
  }
  // The swing feet do follow their new commands (they are still feasible).
  for (std::size_t i = 2; i < base.size(); ++i)
    EXPECT_LT((taskAcceleration(wild[i], qdd_wild) - wild[i].acc_cmd).norm(), 1e-8 * (1.0 + qdd_wild.norm()))
        << wild[i].name;
}

TEST_F(WbicTest, OverConstrainedLowerTaskLeavesContactsAndTrunkAlone) {
  // Standing on four feet only the six base DOF are free, used up by orientation and position; a
  // task on a stance foot and a second, contradicting position task must change nothing.
  Wbic wbic;
  const RobotState s = support::standingState();
  const ContactSet contacts = contactsOf({Leg::FR, Leg::FL, Leg::RR, Leg::RL});
  model_.update(s);
  const std::vector<WbcTask> base = controllerTasks(model_, s, contacts);
  ASSERT_EQ(base.size(), 2u);
  const Vec18 qdd = wbic.solve(model_, contacts, base, Vec12::Zero()).qdd_tasks;
  for (const WbcTask& t : base)
    EXPECT_LT((taskAcceleration(t, qdd) - t.acc_cmd).norm(), 1e-8 * (1.0 + qdd.norm())) << t.name;

  std::vector<WbcTask> more = base;
  LinearTarget lift;
  lift.position_world = model_.footPosition(Leg::FL) + Vec3(0, 0, 0.1);
  more.push_back(footPositionTask(model_, Leg::FL, lift, {Vec3::Constant(500), Vec3::Constant(10)}));
  LinearTarget elsewhere;
  elsewhere.position_world = s.position_world + Vec3(0.3, 0.2, -0.1);
  more.push_back(bodyPositionTask(s, elsewhere, {Vec3::Constant(100), Vec3::Constant(10)}));
  const Vec18 qdd_more = wbic.solve(model_, contacts, more, Vec12::Zero()).qdd_tasks;
  EXPECT_LT((qdd_more - qdd).norm(), 1e-8 * (1.0 + qdd.norm())) << (qdd_more - qdd).transpose();
}

TEST_F(WbicTest, CascadeMatchesALexicographicLeastSquaresReference) {
  // Random states, random stance sets and a hierarchy with conflicts in the middle: the posture task
  // (12 rows) only partly fits and the body position below it has nothing left. What each level
  // achieves is unique, so it must equal the reference's.
  Wbic wbic;
  for (int trial = 0; trial < 10; ++trial) {
    const RobotState s = randomState(rng_);
    const ContactSet contacts = randomContacts(rng_);
    model_.update(s);
    std::vector<WbcTask> all = controllerTasks(model_, s, contacts);
    WbcTask posture;
    posture.name = "posture";
    posture.jacobian = MatX::Zero(kNumJoints, kNumDofs);
    posture.jacobian.rightCols<kNumJoints>().setIdentity();
    posture.jdot_qdot = VecX::Zero(kNumJoints);
    posture.acc_cmd = 20.0 * randomMatrix(kNumJoints, 1, rng_);
    // Order: orientation, swing feet, posture, then position (starved).
    std::vector<WbcTask> tasks = {all[0]};
    for (std::size_t i = 2; i < all.size(); ++i) tasks.push_back(all[i]);
    tasks.push_back(posture);
    tasks.push_back(all[1]);

    std::vector<Level> levels;
    MatX Jc;
    VecX jc_bias;
    contactJacobian(model_, contacts, Jc, jc_bias);
    levels.push_back({Jc, -jc_bias});
    for (const WbcTask& t : tasks) levels.push_back({t.jacobian, t.acc_cmd - t.jdot_qdot});
    const VecX x_ref = lexicographicSolve(levels, kNumDofs);

    const Vec18 qdd = wbic.solve(model_, contacts, tasks, Vec12::Zero()).qdd_tasks;
    ASSERT_TRUE(qdd.allFinite());
    const double scale = 1.0 + x_ref.norm();
    for (std::size_t i = 0; i < levels.size(); ++i) {
      EXPECT_LT((levels[i].J * qdd - levels[i].J * x_ref).norm(), 1e-7 * scale)
          << "trial " << trial << " level " << i << (i == 0 ? " (contact)" : " " + tasks[i - 1].name);
    }
  }
}

// ---------------------------------------------------------------------------------------------------
// Failure reporting.
//
// By construction the relaxation QP is feasible whenever 0 <= max_normal_force: f = 0 satisfies the
// pyramid, and δ_fb (acting through the invertible base block of the mass matrix) then satisfies the
// six base equations for any q̈ and f. So no state or task set makes it infeasible; an inconsistent
// force bound does, as does non-finite data.

TEST_F(WbicTest, ContradictoryForceBoundsAreReportedAsInfeasible) {
  WbicSettings params;
  params.max_normal_force = -1.0;  // f_z >= 0 and f_z <= -1
  Wbic wbic(params);
  const RobotState s = support::standingState();
  const ContactSet contacts = contactsOf({Leg::FR, Leg::RL});
  model_.update(s);
  const WbicResult r = wbic.solve(model_, contacts, controllerTasks(model_, s, contacts), Vec12::Zero());
  EXPECT_EQ(r.status, qp::QpStatus::kInfeasible);
}

TEST_F(WbicTest, NonFiniteInputsAreNotReportedAsSolved) {
  const WbicSettings params;
  Wbic wbic(params);
  const ContactSet contacts = contactsOf({Leg::FR, Leg::RL});
  const RobotState good = support::trotState();

  // A NaN joint velocity in the state (a broken estimate).
  RobotState bad = good;
  bad.qd[4] = kNaN;
  model_.update(bad);
  WbicResult r = wbic.solve(model_, contacts, controllerTasks(model_, bad, contacts), Vec12::Zero());
  EXPECT_NE(r.status, qp::QpStatus::kSolved);

  // A NaN in the MPC forces.
  model_.update(good);
  Vec12 f_mpc = feasibleForces(rng_, contacts, kMu, params.max_normal_force);
  f_mpc[2] = kNaN;
  r = wbic.solve(model_, contacts, controllerTasks(model_, good, contacts), f_mpc);
  EXPECT_NE(r.status, qp::QpStatus::kSolved);

  // A NaN task Jacobian (a broken attitude estimate reaching only the trunk tasks): it must not be
  // mistaken for a task with nothing left to do and skipped.
  std::vector<WbcTask> tasks = controllerTasks(model_, good, contacts);
  tasks.front().jacobian(0, 3) = kNaN;
  r = wbic.solve(model_, contacts, tasks, Vec12::Zero());
  EXPECT_NE(r.status, qp::QpStatus::kSolved);

  // A NaN swing-foot target.
  tasks = controllerTasks(model_, good, contacts);
  tasks.back().acc_cmd[1] = kNaN;
  r = wbic.solve(model_, contacts, tasks, Vec12::Zero());
  EXPECT_NE(r.status, qp::QpStatus::kSolved);

  // The solver recovers: the next good tick is solved and consistent.
  f_mpc = feasibleForces(rng_, contacts, kMu, params.max_normal_force);
  r = wbic.solve(model_, contacts, controllerTasks(model_, good, contacts), f_mpc);
  expectPhysicallyConsistent(model_, dynamics_, good, contacts, params, r);
}

}  // namespace
}  // namespace quietstep::wbc
