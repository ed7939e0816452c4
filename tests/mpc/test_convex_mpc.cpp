// Tests of the convex MPC baseline: the linear model and its discretisation against
// independent integrations, the condensed QP against rollouts, and the behaviour of
// ConvexMpc on Go1-like problems (standing, trot, forward and yaw references, limits,
// invalid input).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "quietstep/common/so3.h"
#include "quietstep/mpc/convex_mpc.h"
#include "quietstep/mpc/convex_mpc_model.h"

namespace quietstep::mpc {
namespace {

using cmpc::kNu;
using cmpc::kNx;
using cmpc::Mat13;
using cmpc::Mat13x12;
using cmpc::Vec13;

constexpr double kMass = 13.1;
constexpr double kGravity = 9.81;
constexpr double kWeight = kMass * kGravity;
constexpr double kComHeight = 0.30;

SrbParams go1Params() {
  SrbParams params;
  params.mass = kMass;
  params.inertia_body = Vec3(0.107, 0.38, 0.45).asDiagonal();
  params.gravity_world = Vec3(0, 0, -kGravity);
  params.friction_coefficient = 0.4;
  params.max_normal_force = 150.0;
  return params;
}

// Foot under the hip, relative to the COM, body axes: (+-0.19, +-0.13, -COM height).
Vec3 nominalFootBody(Leg leg) { return Vec3(0.19 * frontSign(leg), 0.13 * leftSign(leg), -kComHeight); }

struct ProblemSpec {
  int horizon = 20;
  double dt = 0.025;
  bool trot = false;                  // diagonal pairs FR+RL then FL+RR, swapping every 10 steps
  double yaw0 = 0.0;                  // current yaw
  Vec3 velocity_body = Vec3::Zero();  // reference velocity, in the current heading frame
  double yaw_rate = 0.0;              // reference yaw rate
};

bool inStance(const ProblemSpec& spec, int k, Leg leg) {
  if (!spec.trot) return true;
  const bool first_pair = leg == Leg::FR || leg == Leg::RL;
  return ((k / 10) % 2 == 0) == first_pair;
}

// A problem at x0 = (0, 0, 0.3) and rest with heading yaw0. The reference moves with the
// commanded velocity; a stance foot is planted under its hip at the reference COM of the
// middle of its stance segment (the current one at x0's COM: already planted).
MpcProblem makeProblem(const ProblemSpec& spec) {
  MpcProblem problem;
  problem.time = 1.5;
  problem.dt = spec.dt;
  problem.horizon = spec.horizon;
  problem.params = go1Params();
  problem.x0.com_world = Vec3(0, 0, kComHeight);
  problem.x0.rotation = so3::rotationZ(spec.yaw0);
  const Vec3 velocity_world = problem.x0.rotation * spec.velocity_body;
  for (int k = 0; k < spec.horizon; ++k) {
    SrbState ref;
    const double t = (k + 1) * spec.dt;
    ref.com_world = problem.x0.com_world + velocity_world * t;
    ref.rotation = so3::rotationZ(spec.yaw0 + spec.yaw_rate * t);
    ref.velocity_world = velocity_world;
    ref.omega_body = Vec3(0, 0, spec.yaw_rate);
    problem.reference.push_back(ref);
  }
  for (int k = 0; k < spec.horizon; ++k) {
    gait::ContactFlags flags{};
    std::array<Vec3, kNumLegs> feet;
    for (Leg leg : kAllLegs) {
      flags[legIndex(leg)] = inStance(spec, k, leg);
      const int segment_start = spec.trot ? 10 * (k / 10) : 0;
      const Vec3 com = segment_start == 0
                           ? problem.x0.com_world
                           : problem.reference[std::min(segment_start + 4, spec.horizon - 1)].com_world;
      feet[legIndex(leg)] = com + problem.x0.rotation * nominalFootBody(leg);
    }
    problem.contacts.push_back(flags);
    problem.feet_world.push_back(feet);
  }
  return problem;
}

MpcSolution solve(const MpcProblem& problem, const ConvexMpcSettings& weights = {}) {
  ConvexMpc mpc(weights);
  mpc.setProblem(problem);
  mpc.iterate();
  return mpc.solution();
}

Vec3 legForce(const Vec12& forces, Leg leg) { return forces.segment<3>(footBlock(leg)); }

Vec3 netForce(const Vec12& forces) {
  Vec3 sum = Vec3::Zero();
  for (Leg leg : kAllLegs) sum += legForce(forces, leg);
  return sum;
}

Vec3 netMoment(const Vec12& forces, const std::array<Vec3, kNumLegs>& feet_world, const Vec3& com_world) {
  Vec3 sum = Vec3::Zero();
  for (Leg leg : kAllLegs) sum += (feet_world[legIndex(leg)] - com_world).cross(legForce(forces, leg));
  return sum;
}

// ---------------------------------------------------------------------------------------------
// The linear model
// ---------------------------------------------------------------------------------------------

cmpc::FeetWorld randomLevers(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  cmpc::FeetWorld levers;
  for (Vec3& r : levers) r = Vec3(u(rng), u(rng), -0.3 + 0.1 * u(rng));
  return levers;
}

Vec13 randomState(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec13 x;
  for (int i = 0; i < kNx; ++i) x(i) = u(rng);
  x(cmpc::kOne) = 1.0;
  return x;
}

// The continuous model against the rigid-body equations written out by hand.
TEST(ConvexMpcModel, ContinuousModelMatchesLinearisedRigidBodyEquations) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  const SrbParams params = go1Params();
  const double yaw = 0.7;
  const cmpc::FeetWorld levers = randomLevers(rng);
  const Mat13 A = cmpc::continuousA(yaw, params.gravity_world);
  const Mat13x12 B = cmpc::continuousB(yaw, params.mass, params.inertia_body, levers);
  for (int trial = 0; trial < 5; ++trial) {
    const Vec13 x = randomState(rng);
    Vec12 f;
    for (int i = 0; i < kNu; ++i) f(i) = u(rng);
    const Mat3 Rz = so3::rotationZ(yaw);
    const Mat3 inertia_world = Rz * params.inertia_body * Rz.transpose();
    Vec3 moment = Vec3::Zero(), force = Vec3::Zero();
    for (int leg = 0; leg < kNumLegs; ++leg) {
      moment += levers[leg].cross(f.segment<3>(3 * leg));
      force += f.segment<3>(3 * leg);
    }
    Vec13 expected;
    expected << Rz.transpose() * x.segment<3>(cmpc::kOmega), x.segment<3>(cmpc::kVel),
        inertia_world.ldlt().solve(moment), force / params.mass + params.gravity_world, 0.0;
    EXPECT_LT((A * x + B * f - expected).norm(), 1e-12 * (1.0 + expected.norm()));
  }
}

// A_d and B_d against RK4 (many small steps) of the augmented system d/dt [x; u] = [[A, B], [0, 0]] [x; u].
TEST(ConvexMpcModel, DiscretisationMatchesFineRk4Integration) {
  std::mt19937 rng(2);
  const SrbParams params = go1Params();
  for (double yaw : {0.0, 0.7, -2.9}) {
    const double dt = 0.025;
    const Mat13 A = cmpc::continuousA(yaw, params.gravity_world);
    const Mat13x12 B = cmpc::continuousB(yaw, params.mass, params.inertia_body, randomLevers(rng));
    Mat13 A_d, input_gain;
    cmpc::discretise(A, dt, A_d, input_gain);

    MatX M = MatX::Zero(kNx + kNu, kNx + kNu);
    M.topLeftCorner(kNx, kNx) = A;
    M.topRightCorner(kNx, kNu) = B;
    MatX Phi = MatX::Identity(kNx + kNu, kNx + kNu);
    const int steps = 1000;
    const double h = dt / steps;
    for (int i = 0; i < steps; ++i) {
      const MatX k1 = M * Phi;
      const MatX k2 = M * (Phi + 0.5 * h * k1);
      const MatX k3 = M * (Phi + 0.5 * h * k2);
      const MatX k4 = M * (Phi + h * k3);
      Phi += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    EXPECT_LT((A_d - Phi.topLeftCorner(kNx, kNx)).cwiseAbs().maxCoeff(), 1e-12) << "yaw " << yaw;
    EXPECT_LT((input_gain * B - Phi.topRightCorner(kNx, kNu)).cwiseAbs().maxCoeff(), 1e-12) << "yaw " << yaw;
  }
}

// With no forces the discrete model is exact free flight: p + v dt + g dt^2 / 2.
TEST(ConvexMpcModel, DiscretisationIsExactForBallisticMotion) {
  const Vec3 gravity(0, 0, -kGravity);
  Mat13 A_d, input_gain;
  cmpc::discretise(cmpc::continuousA(0.3, gravity), 0.04, A_d, input_gain);
  std::mt19937 rng(3);
  const Vec13 x = randomState(rng);
  const Vec13 next = A_d * x;
  const Vec3 p = x.segment<3>(cmpc::kPos), v = x.segment<3>(cmpc::kVel);
  EXPECT_LT((next.segment<3>(cmpc::kPos) - (p + 0.04 * v + 0.5 * 0.04 * 0.04 * gravity)).norm(), 1e-14);
  EXPECT_LT((next.segment<3>(cmpc::kVel) - (v + 0.04 * gravity)).norm(), 1e-14);
  EXPECT_LT((next.segment<3>(cmpc::kOmega) - x.segment<3>(cmpc::kOmega)).norm(), 1e-14);
  EXPECT_DOUBLE_EQ(next(cmpc::kOne), 1.0);
}

TEST(ConvexMpcModel, StateVectorRoundTripAndYawUnwrap) {
  SrbState s;
  s.com_world = Vec3(0.1, -0.2, 0.3);
  s.rotation = (Eigen::AngleAxisd(3.0, Vec3::UnitZ()) * Eigen::AngleAxisd(0.1, Vec3::UnitY()) *
                Eigen::AngleAxisd(-0.05, Vec3::UnitX()))
                   .toRotationMatrix();
  s.velocity_world = Vec3(0.5, 0.1, 0.0);
  s.omega_body = Vec3(0.2, -0.1, 0.7);
  const Vec13 x = cmpc::stateVector(s, -3.0);  // yaw 3.0 seen from -3.0 unwraps to 3.0 - 2 pi
  EXPECT_NEAR(x(cmpc::kTheta + 2), 3.0 - 2.0 * M_PI, 1e-12);
  EXPECT_LT((x.segment<3>(cmpc::kOmega) - s.rotation * s.omega_body).norm(), 1e-12);
  const SrbState back = cmpc::srbState(x);
  EXPECT_LT((back.rotation - s.rotation).norm(), 1e-12);
  EXPECT_LT((back.omega_body - s.omega_body).norm(), 1e-12);
  EXPECT_LT((back.com_world - s.com_world).norm(), 1e-15);
  EXPECT_NEAR(cmpc::unwrapAngle(0.1, 4.0 * M_PI), 0.1 + 4.0 * M_PI, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// The condensed QP
// ---------------------------------------------------------------------------------------------

struct Condensed {
  cmpc::LinearModel model;
  cmpc::ForceLayout layout;
  cmpc::CondensedQp qp;
  Vec13 q_diag;
  double alpha = 0.0;
};

Condensed condenseProblem(const MpcProblem& problem, const ConvexMpcSettings& weights = {}) {
  Condensed c;
  c.q_diag = cmpc::stateWeightDiagonal(weights);
  c.alpha = weights.force;
  cmpc::buildLinearModel(problem, c.model);
  c.layout.build(problem.contacts);
  cmpc::condense(c.model, c.layout, c.q_diag, c.alpha, c.qp);
  return c;
}

// Full 12-force vectors of every step from the stance variables U, counted here
// independently of ForceLayout: step-major, legs in FR, FL, RR, RL order.
std::vector<Vec12> expandForces(const VecX& U, const gait::ContactTable& contacts) {
  std::vector<Vec12> forces(contacts.size(), Vec12::Zero());
  int next = 0;
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    for (int leg = 0; leg < kNumLegs; ++leg) {
      if (!contacts[k][leg]) continue;
      forces[k].segment<3>(3 * leg) = U.segment<3>(next);
      next += 3;
    }
  }
  EXPECT_EQ(next, U.size());
  return forces;
}

std::vector<Vec13> rollout(const cmpc::LinearModel& model, const std::vector<Vec12>& forces) {
  std::vector<Vec13> states;
  Vec13 x = model.x0;
  for (std::size_t k = 0; k < forces.size(); ++k) {
    x = model.A_d * x + model.B_d[k] * forces[k];
    states.push_back(x);
  }
  return states;
}

double rolloutCost(const Condensed& c, const VecX& U, const gait::ContactTable& contacts) {
  const std::vector<Vec12> forces = expandForces(U, contacts);
  const std::vector<Vec13> states = rollout(c.model, forces);
  double cost = 0.0;
  for (std::size_t k = 0; k < states.size(); ++k) {
    const Vec13 e = states[k] - c.model.x_ref[k];
    cost += e.dot(c.q_diag.asDiagonal() * e) + c.alpha * forces[k].squaredNorm();
  }
  return cost;
}

double qpCost(const Condensed& c, const VecX& U) {
  return 0.5 * U.dot(c.qp.dense.H * U) + c.qp.dense.g.dot(U) + c.qp.constant;
}

VecX randomForces(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-40.0, 80.0);
  VecX U(n);
  for (int i = 0; i < n; ++i) U(i) = u(rng);
  return U;
}

ProblemSpec turningTrot() {
  ProblemSpec spec;
  spec.trot = true;
  spec.yaw0 = 0.6;
  spec.velocity_body = Vec3(1.0, 0.2, 0.0);
  spec.yaw_rate = 0.5;
  return spec;
}

TEST(ConvexMpcCondense, LayoutCountsStanceFeetStepMajor) {
  const MpcProblem problem = makeProblem(turningTrot());
  cmpc::ForceLayout layout;
  layout.build(problem.contacts);
  EXPECT_EQ(layout.numVariables(), 20 * 2 * 3);
  EXPECT_EQ(layout.column[0][legIndex(Leg::FR)], 0);
  EXPECT_EQ(layout.column[0][legIndex(Leg::FL)], -1);
  EXPECT_EQ(layout.column[0][legIndex(Leg::RL)], 3);
  EXPECT_EQ(layout.column[10][legIndex(Leg::FL)], 60);
  EXPECT_EQ(layout.column[10][legIndex(Leg::RR)], 63);
}

TEST(ConvexMpcCondense, PredictionMatchesStepByStepSimulation) {
  const MpcProblem problem = makeProblem(turningTrot());
  const Condensed c = condenseProblem(problem);
  std::mt19937 rng(4);
  for (int trial = 0; trial < 3; ++trial) {
    const VecX U = randomForces(rng, c.layout.numVariables());
    const VecX X = c.qp.A_qp * c.model.x0 + c.qp.B_qp * U;
    const std::vector<Vec13> states = rollout(c.model, expandForces(U, problem.contacts));
    for (int k = 0; k < problem.horizon; ++k) {
      EXPECT_LT((X.segment<kNx>(kNx * k) - states[k]).norm(), 1e-10 * (1.0 + states[k].norm()))
          << "step " << k;
    }
  }
}

TEST(ConvexMpcCondense, QuadraticCostEqualsRolloutCost) {
  const MpcProblem problem = makeProblem(turningTrot());
  const Condensed c = condenseProblem(problem);
  EXPECT_NEAR(qpCost(c, VecX::Zero(c.layout.numVariables())),
              rolloutCost(c, VecX::Zero(c.layout.numVariables()), problem.contacts), 1e-10);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    const VecX U = randomForces(rng, c.layout.numVariables());
    const double rollout_cost = rolloutCost(c, U, problem.contacts);
    EXPECT_NEAR(qpCost(c, U), rollout_cost, 1e-10 * rollout_cost);
  }
}

// Gradient H U + g and Hessian columns against central finite differences of the rollout cost.
TEST(ConvexMpcCondense, GradientAndHessianMatchFiniteDifferencesOfRolloutCost) {
  const MpcProblem problem = makeProblem(turningTrot());
  const Condensed c = condenseProblem(problem);
  std::mt19937 rng(6);
  const VecX U = randomForces(rng, c.layout.numVariables());
  const VecX gradient = c.qp.dense.H * U + c.qp.dense.g;
  const double h = 1e-2;  // the cost is quadratic: central differences are exact up to rounding
  for (int i = 0; i < c.layout.numVariables(); i += 7) {
    VecX plus = U, minus = U;
    plus(i) += h;
    minus(i) -= h;
    const double fd =
        (rolloutCost(c, plus, problem.contacts) - rolloutCost(c, minus, problem.contacts)) / (2 * h);
    EXPECT_NEAR(gradient(i), fd, 1e-6 * (1.0 + std::abs(fd))) << "variable " << i;
    for (int j = 0; j < c.layout.numVariables(); j += 11) {
      VecX pp = U, pm = U, mp = U, mm = U;
      pp(i) += h, pp(j) += h;
      pm(i) += h, pm(j) -= h;
      mp(i) -= h, mp(j) += h;
      mm(i) -= h, mm(j) -= h;
      const double fd2 = (rolloutCost(c, pp, problem.contacts) - rolloutCost(c, pm, problem.contacts) -
                          rolloutCost(c, mp, problem.contacts) + rolloutCost(c, mm, problem.contacts)) /
                         (4 * h * h);
      EXPECT_NEAR(c.qp.dense.H(i, j), fd2, 1e-4 * (1e-3 + std::abs(fd2))) << "H(" << i << ", " << j << ")";
    }
  }
}

// The O(N^2) recursion against the naive dense products of the stacked matrices.
TEST(ConvexMpcCondense, RecursionMatchesNaiveDenseProducts) {
  const MpcProblem problem = makeProblem(turningTrot());
  const Condensed c = condenseProblem(problem);
  const int N = problem.horizon;
  VecX s(kNx * N), X_ref(kNx * N);
  for (int k = 0; k < N; ++k) {
    s.segment<kNx>(kNx * k) = c.q_diag;
    X_ref.segment<kNx>(kNx * k) = c.model.x_ref[k];
  }
  const MatX& B = c.qp.B_qp;
  const MatX H = 2.0 * (B.transpose() * s.asDiagonal() * B + c.alpha * MatX::Identity(B.cols(), B.cols()));
  const VecX g = 2.0 * B.transpose() * s.asDiagonal() * (c.qp.A_qp * c.model.x0 - X_ref);
  EXPECT_LT((c.qp.dense.H - H).cwiseAbs().maxCoeff(), 1e-12 * H.cwiseAbs().maxCoeff());
  EXPECT_LT((c.qp.dense.g - g).cwiseAbs().maxCoeff(), 1e-12 * g.cwiseAbs().maxCoeff());
  EXPECT_EQ((c.qp.dense.H - c.qp.dense.H.transpose()).cwiseAbs().maxCoeff(), 0.0);
}

TEST(ConvexMpcCondense, ConstraintRowsArePyramidAndNormalLimit) {
  cmpc::ForceLayout layout;
  layout.build(gait::ContactTable{{true, false, false, false}});
  qp::DenseQp dense;
  cmpc::buildForceConstraints(layout, 0.4, 150.0, 0.0, dense);
  ASSERT_EQ(dense.A_in.rows(), cmpc::kRowsPerFoot);
  ASSERT_EQ(dense.A_in.cols(), 3);
  EXPECT_EQ(dense.A_eq.rows(), 0);
  auto feasible = [&](const Vec3& f) { return ((dense.A_in * f - dense.b_in).array() >= 0.0).all(); };
  EXPECT_TRUE(feasible(Vec3(0.39, -0.39, 1.0)));
  EXPECT_TRUE(feasible(Vec3(0, 0, 150.0)));
  EXPECT_TRUE(feasible(Vec3::Zero()));
  EXPECT_FALSE(feasible(Vec3(0.41, 0, 1.0)));
  EXPECT_FALSE(feasible(Vec3(0, -0.41, 1.0)));
  EXPECT_FALSE(feasible(Vec3(0, 0, 150.1)));
  EXPECT_FALSE(feasible(Vec3(0, 0, -1e-3)));  // f_z >= 0 follows from the pyramid rows
}

// ---------------------------------------------------------------------------------------------
// ConvexMpc
// ---------------------------------------------------------------------------------------------

TEST(ConvexMpc, NotSolvedBeforeFirstIterate) {
  ConvexMpc mpc;
  EXPECT_EQ(mpc.name(), "cmpc");
  EXPECT_EQ(mpc.solution().status, MpcStatus::kNotSolved);
  EXPECT_FALSE(mpc.solution().valid());
}

// Checks one step of a standing solution: weight carried evenly, no net horizontal force or moment.
void expectStandingForces(const MpcProblem& problem, const Vec12& f, int k, double rel_tol) {
  const Vec3 net = netForce(f);
  EXPECT_NEAR(net.z(), kWeight, rel_tol * kWeight) << "step " << k;
  EXPECT_NEAR(net.head<2>().norm(), 0.0, 1e-6 * kWeight) << "step " << k;
  for (Leg leg : kAllLegs) {
    EXPECT_NEAR(legForce(f, leg).z(), kWeight / 4, rel_tol * kWeight / 4) << legName(leg) << " step " << k;
  }
  EXPECT_LT(netMoment(f, problem.feet_world[k], problem.x0.com_world).norm(), 1e-6 * kWeight) << "step " << k;
}

// With the Cheetah weights (alpha = 4e-5) the force penalty outweighs the little a late
// force changes of the (unweighted-terminal) horizon: the planned support sags over the last
// steps, by design of the cost. The applied step 0 holds the weight.
TEST(ConvexMpc, StandingStillHoldsTheWeightEvenlyOnFourFeet) {
  const MpcProblem problem = makeProblem(ProblemSpec{});
  const MpcSolution solution = solve(problem);
  ASSERT_EQ(solution.status, MpcStatus::kOk);
  ASSERT_TRUE(solution.valid());
  EXPECT_EQ(solution.time, problem.time);
  EXPECT_EQ(solution.dt, problem.dt);
  ASSERT_EQ(solution.forces_world.size(), 20u);
  ASSERT_EQ(solution.predicted.size(), 20u);
  EXPECT_GT(solution.solve_time_s, 0.0);
  expectStandingForces(problem, solution.forces_world[0], 0, 0.01);
  for (int k = 0; k < problem.horizon; ++k) {
    EXPECT_LT(netMoment(solution.forces_world[k], problem.feet_world[k], problem.x0.com_world).norm(),
              1e-6 * kWeight);
  }
}

// With a negligible force penalty every step of the plan holds the weight, and the body stays put.
TEST(ConvexMpc, StandingStillWithNegligibleForcePenaltyHoldsTheWeightAtEveryStep) {
  const MpcProblem problem = makeProblem(ProblemSpec{});
  ConvexMpcSettings weights;
  weights.force = 1e-9;
  const MpcSolution solution = solve(problem, weights);
  ASSERT_EQ(solution.status, MpcStatus::kOk);
  for (int k = 0; k < problem.horizon; ++k) {
    expectStandingForces(problem, solution.forces_world[k], k, 0.005);
    EXPECT_LT((solution.predicted[k].com_world - problem.x0.com_world).norm(), 1e-4);
    EXPECT_LT((solution.predicted[k].rotation - Mat3::Identity()).norm(), 1e-4);
    EXPECT_LT(solution.predicted[k].velocity_world.norm(), 1e-3);
  }
}

// The lever arms follow the planned feet: B_d of step k is built from feet_world[k] about
// the midpoint of the step's reference COM segment.
TEST(ConvexMpcModel, InputMatrixUsesThePlannedFeetOfEachStep) {
  const MpcProblem problem = makeProblem(turningTrot());
  cmpc::LinearModel model;
  cmpc::buildLinearModel(problem, model);
  const double yaw = so3::rollPitchYaw(problem.x0.rotation).z();
  Mat13 A_d, input_gain;
  cmpc::discretise(cmpc::continuousA(yaw, problem.params.gravity_world), problem.dt, A_d, input_gain);
  for (int k : {0, 1, 12, 19}) {
    const Vec3 start = k == 0 ? problem.x0.com_world : problem.reference[k - 1].com_world;
    const Vec3 com_mid = 0.5 * (start + problem.reference[k].com_world);
    cmpc::FeetWorld levers;
    for (int leg = 0; leg < kNumLegs; ++leg) levers[leg] = problem.feet_world[k][leg] - com_mid;
    const Mat13x12 expected =
        input_gain * cmpc::continuousB(yaw, problem.params.mass, problem.params.inertia_body, levers);
    EXPECT_LT((model.B_d[k] - expected).cwiseAbs().maxCoeff(), 1e-15) << "step " << k;
  }
  EXPECT_GT((model.B_d[0] - model.B_d[19]).cwiseAbs().maxCoeff(), 1e-4);
}

// Behaviourally: with all four feet 0.1 m further forward from step 10 on, the static balance
// about the (unmoved) COM puts 0.09 / 0.38 of the weight on the front pair. Frozen step-0
// lever arms would keep it at half. (A negligible force penalty makes the plan track.)
TEST(ConvexMpc, LeverArmsFollowThePlannedFeetOverTheHorizon) {
  MpcProblem problem = makeProblem(ProblemSpec{});
  for (int k = 10; k < problem.horizon; ++k) {
    for (Vec3& foot : problem.feet_world[k]) foot.x() += 0.1;
  }
  ConvexMpcSettings weights;
  weights.force = 1e-9;
  const MpcSolution solution = solve(problem, weights);
  ASSERT_EQ(solution.status, MpcStatus::kOk);
  for (int k : {0, 3}) {
    const Vec12& f = solution.forces_world[k];
    EXPECT_NEAR(legForce(f, Leg::FR).z() + legForce(f, Leg::FL).z(), kWeight / 2, 0.01 * kWeight) << k;
  }
  for (int k : {13, 14, 15}) {
    const Vec12& f = solution.forces_world[k];
    EXPECT_NEAR(legForce(f, Leg::FR).z() + legForce(f, Leg::FL).z(), kWeight * 0.09 / 0.38, 0.02 * kWeight)
        << k;
  }
}

struct ConstraintReport {
  double max_friction_ratio = 0.0;  // max over stance feet of max(|f_x|, |f_y|) / (mu f_z)
  double max_normal = 0.0;
};

// Checks the friction pyramid and 0 <= f_z <= f_max on stance feet and exact zeros on swing feet.
ConstraintReport checkConstraints(const MpcProblem& problem, const MpcSolution& solution) {
  const double mu = problem.params.friction_coefficient;
  const double f_max = problem.params.max_normal_force;
  const double tol = 1e-6;
  ConstraintReport report;
  for (int k = 0; k < problem.horizon; ++k) {
    for (Leg leg : kAllLegs) {
      const Vec3 f = legForce(solution.forces_world[k], leg);
      if (!problem.contacts[k][legIndex(leg)]) {
        EXPECT_EQ(f, Vec3::Zero()) << "swing " << legName(leg) << " step " << k;
        continue;
      }
      EXPECT_GE(f.z(), -tol);
      EXPECT_LE(f.z(), f_max + tol);
      EXPECT_LE(std::abs(f.x()), mu * f.z() + tol) << legName(leg) << " step " << k;
      EXPECT_LE(std::abs(f.y()), mu * f.z() + tol) << legName(leg) << " step " << k;
      if (f.z() > 1.0) {
        report.max_friction_ratio =
            std::max(report.max_friction_ratio, f.head<2>().cwiseAbs().maxCoeff() / (mu * f.z()));
      }
      report.max_normal = std::max(report.max_normal, f.z());
    }
  }
  return report;
}

TEST(ConvexMpc, TrotRespectsFrictionPyramidAndNormalLimits) {
  ProblemSpec spec;
  spec.trot = true;
  spec.velocity_body = Vec3(2.0, 1.5, 0.0);  // aggressive: the friction limit must become active
  spec.yaw_rate = 2.0;
  const MpcProblem problem = makeProblem(spec);
  const MpcSolution solution = solve(problem);
  ASSERT_EQ(solution.status, MpcStatus::kOk);
  const ConstraintReport report = checkConstraints(problem, solution);
  EXPECT_GT(report.max_friction_ratio, 0.999) << "the test should exercise the friction limit";
  EXPECT_GT(solution.qp_iterations, 0);
}

// The smallest normal force on a stance foot over the horizon.
double minStanceNormalForce(const MpcProblem& problem, const MpcSolution& solution) {
  double lowest = 1e9;
  for (int k = 0; k < problem.horizon; ++k)
    for (Leg leg : kAllLegs)
      if (problem.contacts[k][legIndex(leg)]) lowest = std::min(lowest, legForce(solution.forces_world[k], leg).z());
  return lowest;
}

// A floor on the normal force (the stairs' 10 N): every stance foot carries at least f_min, and the
// pyramid is shifted up by it, |f_x|, |f_y| <= mu (f_z - f_min). Without the floor this plan unloads
// some stance foot below it.
TEST(ConvexMpc, MinNormalForceKeepsEveryStanceFootLoaded) {
  ProblemSpec spec;
  spec.trot = true;
  spec.velocity_body = Vec3(2.0, 1.5, 0.0);
  spec.yaw_rate = 2.0;
  MpcProblem problem = makeProblem(spec);
  constexpr double kFloor = 20.0;
  ASSERT_LT(minStanceNormalForce(problem, solve(problem)), kFloor - 1.0) << "the floor must become active";
  problem.params.min_normal_force = kFloor;
  const MpcSolution solution = solve(problem);
  ASSERT_EQ(solution.status, MpcStatus::kOk);
  EXPECT_GE(minStanceNormalForce(problem, solution), kFloor - 1e-6);
  const double mu = problem.params.friction_coefficient;
  for (int k = 0; k < problem.horizon; ++k)
    for (Leg leg : kAllLegs) {
      if (!problem.contacts[k][legIndex(leg)]) continue;
      const Vec3 f = legForce(solution.forces_world[k], leg);
      EXPECT_LE(f.head<2>().cwiseAbs().maxCoeff(), mu * (f.z() - kFloor) + 1e-6) << legName(leg) << " step " << k;
    }
}

// The returned forces minimise the condensed cost over the feasible set: no convex
// combination with another feasible force plan is cheaper.
TEST(ConvexMpc, SolutionIsOptimalAmongFeasibleForcePlans) {
  ProblemSpec spec = turningTrot();
  spec.velocity_body = Vec3(2.0, 1.0, 0.0);
  const MpcProblem problem = makeProblem(spec);
  const MpcSolution solution = solve(problem);
  ASSERT_EQ(solution.status, MpcStatus::kOk);
  const Condensed c = condenseProblem(problem);
  VecX U_star(c.layout.numVariables());
  for (int k = 0; k < problem.horizon; ++k) {
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const int col = c.layout.column[k][leg];
      if (col >= 0) U_star.segment<3>(col) = solution.forces_world[k].segment<3>(3 * leg);
    }
  }
  const double best = qpCost(c, U_star);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    VecX V(U_star.size());
    for (int j = 0; j < V.size() / 3; ++j) {
      const double fz = 150.0 * unit(rng);
      V.segment<3>(3 * j) = Vec3(0.4 * fz * (2 * unit(rng) - 1), 0.4 * fz * (2 * unit(rng) - 1), fz);
    }
    for (double t : {1e-4, 1e-3, 1e-2, 0.1, 1.0}) {
      EXPECT_GE(qpCost(c, (1 - t) * U_star + t * V), best - 1e-9 * std::abs(best)) << "t " << t;
    }
  }
  // The predicted states are the model's rollout of the returned forces.
  const std::vector<Vec13> states = rollout(c.model, solution.forces_world);
  for (int k = 0; k < problem.horizon; ++k) {
    EXPECT_LT((solution.predicted[k].com_world - states[k].segment<3>(cmpc::kPos)).norm(), 1e-12);
    EXPECT_LT((solution.predicted[k].velocity_world - states[k].segment<3>(cmpc::kVel)).norm(), 1e-12);
  }
}

TEST(ConvexMpc, ForwardVelocityReferencePushesForward) {
  for (double yaw0 : {0.0, 2.5}) {
    ProblemSpec spec;
    spec.trot = true;
    spec.yaw0 = yaw0;
    spec.velocity_body = Vec3(1.0, 0.0, 0.0);
    const MpcProblem problem = makeProblem(spec);
    const MpcSolution solution = solve(problem);
    ASSERT_EQ(solution.status, MpcStatus::kOk);
    const Vec3 heading = so3::rotationZ(yaw0) * Vec3::UnitX();
    EXPECT_GT(netForce(solution.forces_world[0]).dot(heading), 1.0) << "yaw0 " << yaw0;
    checkConstraints(problem, solution);
  }
}

TEST(ConvexMpc, YawRateReferenceTurnsTheBody) {
  for (double rate : {1.0, -1.0}) {
    for (bool trot : {false, true}) {
      ProblemSpec spec;
      spec.trot = trot;
      spec.yaw_rate = rate;
      const MpcProblem problem = makeProblem(spec);
      const MpcSolution solution = solve(problem);
      ASSERT_EQ(solution.status, MpcStatus::kOk);
      const Vec3 moment = netMoment(solution.forces_world[0], problem.feet_world[0], problem.x0.com_world);
      EXPECT_GT(rate * moment.z(), 0.1) << "rate " << rate << " trot " << trot;
    }
  }
}

// Current yaw just below +pi, reference a little further on (just above -pi after wrapping):
// the short way round is a positive turn.
TEST(ConvexMpc, ReferenceYawIsUnwrappedAcrossPi) {
  ProblemSpec spec;
  spec.yaw0 = M_PI - 0.02;
  spec.yaw_rate = 1.0;  // reference yaw passes through pi within the first steps
  const MpcProblem problem = makeProblem(spec);
  ASSERT_LT(so3::rollPitchYaw(problem.reference.back().rotation).z(), 0.0);
  const MpcSolution solution = solve(problem);
  ASSERT_EQ(solution.status, MpcStatus::kOk);
  const Vec3 moment = netMoment(solution.forces_world[0], problem.feet_world[0], problem.x0.com_world);
  EXPECT_GT(moment.z(), 0.1);
  EXPECT_LT(moment.z(), 20.0);  // a 2 pi error would demand a huge moment
}

TEST(ConvexMpc, MaxNormalForceCapsTheForces) {
  MpcProblem problem = makeProblem(ProblemSpec{});
  problem.params.max_normal_force = 10.0;  // the weight needs ~32 N per foot
  const MpcSolution solution = solve(problem);
  ASSERT_EQ(solution.status, MpcStatus::kOk);
  const ConstraintReport report = checkConstraints(problem, solution);
  EXPECT_LE(report.max_normal, 10.0 + 1e-6);
  for (Leg leg : kAllLegs) EXPECT_NEAR(legForce(solution.forces_world[0], leg).z(), 10.0, 1e-6);
  // The body is predicted to fall.
  EXPECT_LT(solution.predicted.back().com_world.z(), kComHeight - 0.05);
}

// With every weight zero, H = 0 is not positive definite: the QP fails, and the forces of
// the previous successful solve (here a flight phase, which needs no QP) are not passed off
// as a solution.
TEST(ConvexMpc, QpFailureIsReportedAndStaleForcesAreDropped) {
  ConvexMpcSettings weights;
  weights.orientation = weights.position = weights.angular_velocity = weights.velocity = Vec3::Zero();
  weights.force = 0.0;
  ConvexMpc mpc(weights);
  MpcProblem flight = makeProblem(ProblemSpec{});
  for (auto& flags : flight.contacts) flags = {false, false, false, false};
  mpc.setProblem(flight);
  ASSERT_EQ(mpc.iterate(), MpcStatus::kOk);
  ASSERT_TRUE(mpc.solution().valid());

  mpc.setProblem(makeProblem(ProblemSpec{}));
  EXPECT_EQ(mpc.iterate(), MpcStatus::kQpFailed);
  EXPECT_EQ(mpc.solution().status, MpcStatus::kQpFailed);
  EXPECT_FALSE(mpc.solution().valid());
  EXPECT_TRUE(mpc.solution().forces_world.empty());
  EXPECT_EQ(mpc.solution().forceAt(1.5), Vec12::Zero());
}

TEST(ConvexMpc, NoStanceFootGivesZeroForcesAndBallisticPrediction) {
  MpcProblem problem = makeProblem(ProblemSpec{});
  for (auto& flags : problem.contacts) flags = {false, false, false, false};
  problem.x0.velocity_world = Vec3(0.5, 0.0, 1.0);
  const MpcSolution solution = solve(problem);
  ASSERT_EQ(solution.status, MpcStatus::kOk);
  ASSERT_EQ(solution.forces_world.size(), 20u);
  EXPECT_EQ(solution.qp_iterations, 0);
  for (int k = 0; k < problem.horizon; ++k) {
    EXPECT_EQ(solution.forces_world[k], Vec12::Zero());
    const double t = (k + 1) * problem.dt;
    const Vec3 expected =
        problem.x0.com_world + problem.x0.velocity_world * t + 0.5 * t * t * Vec3(0, 0, -kGravity);
    EXPECT_LT((solution.predicted[k].com_world - expected).norm(), 1e-12);
  }
}

TEST(ConvexMpc, InvalidProblemsAreRejectedWithoutCrashing) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::pair<const char*, std::function<void(MpcProblem&)>>> corruptions = {
      {"reference too short", [](MpcProblem& p) { p.reference.pop_back(); }},
      {"contacts too long", [](MpcProblem& p) { p.contacts.emplace_back(); }},
      {"feet too short", [](MpcProblem& p) { p.feet_world.pop_back(); }},
      {"horizon 0",
       [](MpcProblem& p) {
         p.horizon = 0;
         p.reference.clear();
         p.contacts.clear();
         p.feet_world.clear();
       }},
      {"horizon mismatch", [](MpcProblem& p) { p.horizon = 10; }},
      {"dt 0", [](MpcProblem& p) { p.dt = 0.0; }},
      {"dt negative", [](MpcProblem& p) { p.dt = -0.025; }},
      {"dt NaN", [nan](MpcProblem& p) { p.dt = nan; }},
      {"x0 NaN", [nan](MpcProblem& p) { p.x0.com_world.x() = nan; }},
      {"x0 omega inf", [](MpcProblem& p) { p.x0.omega_body.z() = std::numeric_limits<double>::infinity(); }},
      {"x0 not a rotation", [](MpcProblem& p) { p.x0.rotation *= 2.0; }},
      {"reference NaN", [nan](MpcProblem& p) { p.reference[7].velocity_world.y() = nan; }},
      {"foot NaN", [nan](MpcProblem& p) { p.feet_world[3][2].z() = nan; }},
      {"mass 0", [](MpcProblem& p) { p.params.mass = 0.0; }},
      {"inertia not SPD", [](MpcProblem& p) { p.params.inertia_body(2, 2) = -0.1; }},
      {"inertia asymmetric", [](MpcProblem& p) { p.params.inertia_body(0, 1) = 0.05; }},
      {"mu 0", [](MpcProblem& p) { p.params.friction_coefficient = 0.0; }},
      {"f_max negative", [](MpcProblem& p) { p.params.max_normal_force = -1.0; }},
      {"f_min negative", [](MpcProblem& p) { p.params.min_normal_force = -1.0; }},
      {"f_min above f_max", [](MpcProblem& p) { p.params.min_normal_force = p.params.max_normal_force + 1.0; }},
      {"f_min NaN", [nan](MpcProblem& p) { p.params.min_normal_force = nan; }},
      {"gravity NaN", [nan](MpcProblem& p) { p.params.gravity_world.z() = nan; }},
  };
  ConvexMpc mpc;
  for (const auto& [name, corrupt] : corruptions) {
    MpcProblem problem = makeProblem(ProblemSpec{});
    corrupt(problem);
    mpc.setProblem(problem);
    EXPECT_EQ(mpc.iterate(), MpcStatus::kInvalidProblem) << name;
    EXPECT_EQ(mpc.solution().status, MpcStatus::kInvalidProblem) << name;
    EXPECT_FALSE(mpc.solution().valid()) << name;
    // A valid problem afterwards is solved again.
    mpc.setProblem(makeProblem(ProblemSpec{}));
    EXPECT_EQ(mpc.iterate(), MpcStatus::kOk) << name;
  }
  ConvexMpc fresh;  // iterate() before any setProblem(): the default problem has no references
  EXPECT_EQ(fresh.iterate(), MpcStatus::kInvalidProblem);
}

TEST(ConvexMpc, HorizonTenAtCheetahStepSolves) {
  ProblemSpec spec;
  spec.horizon = 10;
  spec.dt = 0.026;
  spec.trot = true;
  spec.velocity_body = Vec3(1.0, 0.0, 0.0);
  const MpcProblem problem = makeProblem(spec);
  const MpcSolution solution = solve(problem);
  ASSERT_EQ(solution.status, MpcStatus::kOk);
  EXPECT_EQ(solution.forces_world.size(), 10u);
  checkConstraints(problem, solution);
  EXPECT_GT(netForce(solution.forces_world[0]).x(), 1.0);
}

// ---------------------------------------------------------------------------------------------
// MpcSolution / MpcStatus
// ---------------------------------------------------------------------------------------------

TEST(MpcSolution, ForceAtPicksTheStepContainingTAndHoldsPastTheEnds) {
  MpcSolution solution;
  EXPECT_EQ(solution.forceAt(0.0), Vec12::Zero());
  solution.status = MpcStatus::kOk;
  solution.time = 1.0;
  solution.dt = 0.25;
  for (int k = 0; k < 4; ++k) solution.forces_world.push_back(Vec12::Constant(k));
  EXPECT_EQ(solution.forceAt(0.5), Vec12::Constant(0));  // before the start: the first step
  EXPECT_EQ(solution.forceAt(1.0), Vec12::Constant(0));
  EXPECT_EQ(solution.forceAt(1.2), Vec12::Constant(0));
  EXPECT_EQ(solution.forceAt(1.25), Vec12::Constant(1));
  EXPECT_EQ(solution.forceAt(1.7), Vec12::Constant(2));
  EXPECT_EQ(solution.forceAt(1.99), Vec12::Constant(3));
  EXPECT_EQ(solution.forceAt(100.0), Vec12::Constant(3));  // held past the horizon end
  EXPECT_EQ(solution.forceAt(1e300), Vec12::Constant(3));
  EXPECT_EQ(solution.forceAt(std::numeric_limits<double>::quiet_NaN()), Vec12::Constant(0));
}

TEST(MpcStatus, ToStringNamesEveryStatus) {
  EXPECT_STREQ(toString(MpcStatus::kOk), "ok");
  EXPECT_STREQ(toString(MpcStatus::kNotSolved), "not_solved");
  EXPECT_STREQ(toString(MpcStatus::kQpFailed), "qp_failed");
  EXPECT_STREQ(toString(MpcStatus::kInvalidProblem), "invalid_problem");
}

}  // namespace
}  // namespace quietstep::mpc
