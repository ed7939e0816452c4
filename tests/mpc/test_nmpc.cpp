// The SO(3) RTI-SQP NMPC: its cost derivatives, the filter line search, convergence
// of repeated real-time iterations to the converged SQP solution, physical sanity of
// the plan, and failure reporting.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "quietstep/common/so3.h"
#include "quietstep/mpc/convex_mpc.h"
#include "quietstep/mpc/convex_mpc_sparse.h"
#include "quietstep/mpc/filter_line_search.h"
#include "quietstep/mpc/nmpc.h"

// Counts heap allocations (for the steady-state checks).
#include "support/malloc_counter.h"

namespace quietstep::mpc {
namespace {

constexpr double kMass = 13.1;

Mat3 go1Inertia() {
  Mat3 I;
  I << 0.107, 0.001, -0.002, 0.001, 0.38, 0.0005, -0.002, 0.0005, 0.45;
  return I;
}

// A trot problem: diagonal pairs alternate every `half` steps; feet at the hips on the
// ground, moving with the reference for later stances.
MpcProblem trotProblem(int horizon, double dt, double speed, int half = 10) {
  MpcProblem p;
  p.time = 1.0;
  p.horizon = horizon;
  p.dt = dt;
  p.params.mass = kMass;
  p.params.inertia_body = go1Inertia();
  p.params.friction_coefficient = 0.6;
  p.params.max_normal_force = 200.0;
  p.x0.com_world = Vec3(0.0, 0.0, 0.3);
  p.x0.velocity_world = Vec3(speed, 0.0, 0.0);
  for (int k = 0; k < horizon; ++k) {
    SrbState r = p.x0;
    r.com_world.x() += speed * dt * (k + 1);
    p.reference.push_back(r);
    const bool first_pair = (k / half) % 2 == 0;
    gait::ContactFlags c{};
    c[legIndex(Leg::FR)] = c[legIndex(Leg::RL)] = first_pair;
    c[legIndex(Leg::FL)] = c[legIndex(Leg::RR)] = !first_pair;
    p.contacts.push_back(c);
    std::array<Vec3, kNumLegs> feet;
    const double shift = speed * dt * (k / half) * half;  // feet placed at each new stance
    for (Leg leg : kAllLegs) feet[legIndex(leg)] = Vec3(frontSign(leg) * 0.19 + shift, leftSign(leg) * 0.13, 0.0);
    p.feet_world.push_back(feet);
  }
  return p;
}

MpcProblem standProblem(int horizon) {
  MpcProblem p = trotProblem(horizon, 0.025, 0.0);
  for (auto& c : p.contacts) c = {true, true, true, true};
  return p;
}

TEST(NmpcCost, OrientationErrorJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const Mat3 R_ref = so3::exp(Vec3(u(rng), u(rng), u(rng)));
    const Mat3 R = R_ref * so3::exp(0.5 * Vec3(u(rng), u(rng), u(rng)));
    const Mat3 J = orientationErrorJacobian(R_ref, R);
    for (int i = 0; i < 3; ++i) {
      const Vec3 e = Vec3::Unit(i);
      const Vec3 fd = (orientationError(R_ref, R * so3::exp(h * e)) - orientationError(R_ref, R * so3::exp(-h * e))) /
                      (2 * h);
      EXPECT_LT((fd - J.col(i)).norm(), 1e-8);
    }
  }
  // Small errors: e ~ the rotation vector of R_ref^T R.
  const Vec3 phi(0.01, -0.02, 0.015);
  EXPECT_LT((orientationError(Mat3::Identity(), so3::exp(phi)) - phi).norm(), 1e-5);
}

TEST(FilterLineSearch, AcceptanceRules) {
  const FilterLineSearchSettings s;
  // Constraint step: above g_max only a decrease of the violation is accepted.
  EXPECT_TRUE(filterAccepts(s, {1.0, 5.0}, {0.5, 100.0}, 1.0, -1.0));
  EXPECT_FALSE(filterAccepts(s, {1.0, 5.0}, {1.5, 0.0}, 1.0, -1.0));
  // Cost step: feasible points need Armijo decrease.
  EXPECT_TRUE(filterAccepts(s, {1e-8, 5.0}, {1e-8, 4.0}, 1.0, -1.0));
  EXPECT_FALSE(filterAccepts(s, {1e-8, 5.0}, {1e-8, 5.0 - 1e-6}, 1.0, -1.0));
  // Dual step: either the merit or the violation must improve.
  EXPECT_TRUE(filterAccepts(s, {1e-3, 5.0}, {1e-3, 4.9}, 1.0, 1.0));
  EXPECT_TRUE(filterAccepts(s, {1e-3, 5.0}, {5e-4, 5.5}, 1.0, 1.0));
  EXPECT_FALSE(filterAccepts(s, {1e-3, 5.0}, {2e-3, 5.5}, 1.0, 1.0));
  // Backtracking halves until accepted; a hopeless direction takes no step.
  int calls = 0;
  const LineSearchResult r = filterLineSearch(s, {1e-8, 1.0}, -1.0, [&](double alpha) {
    ++calls;
    return LinePoint{1e-8, 1.0 + (alpha > 0.3 ? 1.0 : -0.5 * alpha)};
  });
  EXPECT_TRUE(r.accepted);
  EXPECT_DOUBLE_EQ(r.alpha, 0.25);
  EXPECT_EQ(calls, 3);
  const LineSearchResult none = filterLineSearch(s, {1e-8, 1.0}, -1.0, [](double) { return LinePoint{1e-8, 2.0}; });
  EXPECT_FALSE(none.accepted);
}

TEST(Nmpc, StandingPlanSharesTheWeight) {
  Nmpc nmpc;
  nmpc.setProblem(standProblem(20));
  for (int i = 0; i < 5; ++i) ASSERT_EQ(nmpc.iterate(), MpcStatus::kOk);
  const MpcSolution& s = nmpc.solution();
  ASSERT_TRUE(s.valid());
  for (int k = 0; k < 20; ++k) {
    Vec3 total = Vec3::Zero();
    for (Leg leg : kAllLegs) total += s.forces_world[k].segment<3>(footBlock(leg));
    EXPECT_NEAR(total.z(), kMass * 9.81, 0.02 * kMass * 9.81) << "step " << k;
    EXPECT_LT(total.head<2>().norm(), 0.5);
  }
  // The body stays put.
  for (const SrbState& x : s.predicted) EXPECT_LT((x.com_world - Vec3(0, 0, 0.3)).norm(), 2e-3);
}

// A known external force (the handler's drag, backward and up) is held by the feet: over the first
// half of the horizon (the part that is used before the next update; the convex MPC has no terminal
// cost and drifts at its end) their forces sum to -(m g + f_ext) on average, and the body stays within
// 1 cm (unheld, the 26 N would move it 19 cm over the 0.5 s horizon).
template <typename Solver>
void expectExternalForceHeld(int iterations) {
  Solver solver;
  MpcProblem p = standProblem(20);
  p.params.external_force_world = Vec3(-18.0, 5.0, 18.0);
  solver.setProblem(p);
  for (int i = 0; i < iterations; ++i) ASSERT_EQ(solver.iterate(), MpcStatus::kOk);
  const MpcSolution& s = solver.solution();
  ASSERT_TRUE(s.valid());
  const Vec3 expected = -(kMass * Vec3(0, 0, -9.81) + p.params.external_force_world);
  Vec3 mean = Vec3::Zero();
  for (int k = 0; k < 10; ++k)
    for (Leg leg : kAllLegs) mean += s.forces_world[k].segment<3>(footBlock(leg)) / 10.0;
  EXPECT_LT((mean - expected).norm(), 0.03 * expected.norm());
  for (int k = 0; k < 10; ++k) EXPECT_LT((s.predicted[k].com_world - Vec3(0, 0, 0.3)).norm(), 0.01) << "step " << k;
}
TEST(Nmpc, PlansToHoldAKnownExternalForce) { expectExternalForceHeld<Nmpc>(5); }
TEST(ConvexMpcSparse, PlansToHoldAKnownExternalForce) { expectExternalForceHeld<ConvexMpcSparse>(1); }

TEST(Nmpc, RespectsFrictionConeNormalBoundsAndSwingFeet) {
  Nmpc nmpc;
  MpcProblem p = trotProblem(24, 0.026, 1.2, 11);
  p.x0.velocity_world = Vec3(0.6, 0.2, 0.0);  // far from the reference: constraints become active
  p.x0.omega_body = Vec3(0.5, -0.4, 0.2);
  nmpc.setProblem(p);
  for (int i = 0; i < 3; ++i) ASSERT_EQ(nmpc.iterate(), MpcStatus::kOk);
  const MpcSolution& s = nmpc.solution();
  const double mu = p.params.friction_coefficient;
  for (int k = 0; k < p.horizon; ++k) {
    for (Leg leg : kAllLegs) {
      const Vec3 f = s.forces_world[k].segment<3>(footBlock(leg));
      if (!p.contacts[k][legIndex(leg)]) {
        EXPECT_EQ(f.norm(), 0.0);
        continue;
      }
      EXPECT_GE(f.z(), -1e-6);
      EXPECT_LE(f.z(), p.params.max_normal_force + 1e-6);
      EXPECT_LE(std::abs(f.x()), mu * f.z() + 1e-6);
      EXPECT_LE(std::abs(f.y()), mu * f.z() + 1e-6);
    }
  }
}

// The stairs' normal-force floor in the NMPC and the sparse convex MPC: every stance foot keeps at
// least f_min, inside the pyramid shifted up by it; the same plan without the floor unloads some
// stance foot below it.
template <class Solver>
void expectFloorHolds(int iterations) {
  MpcProblem p = trotProblem(24, 0.026, 1.2, 11);
  p.x0.velocity_world = Vec3(0.6, 0.2, 0.0);
  p.x0.omega_body = Vec3(0.5, -0.4, 0.2);
  constexpr double kFloor = 20.0;
  auto lowest = [&p](const MpcSolution& s) {
    double f_min = 1e9;
    for (int k = 0; k < p.horizon; ++k)
      for (Leg leg : kAllLegs)
        if (p.contacts[k][legIndex(leg)]) f_min = std::min(f_min, s.forces_world[k][footBlock(leg) + 2]);
    return f_min;
  };
  Solver free_floor;
  free_floor.setProblem(p);
  for (int i = 0; i < iterations; ++i) ASSERT_EQ(free_floor.iterate(), MpcStatus::kOk);
  ASSERT_LT(lowest(free_floor.solution()), kFloor - 1.0) << "the floor must become active";
  p.params.min_normal_force = kFloor;
  Solver solver;
  solver.setProblem(p);
  for (int i = 0; i < iterations; ++i) ASSERT_EQ(solver.iterate(), MpcStatus::kOk);
  const MpcSolution& s = solver.solution();
  EXPECT_GE(lowest(s), kFloor - 1e-6);
  const double mu = p.params.friction_coefficient;
  for (int k = 0; k < p.horizon; ++k)
    for (Leg leg : kAllLegs) {
      if (!p.contacts[k][legIndex(leg)]) continue;
      const Vec3 f = s.forces_world[k].segment<3>(footBlock(leg));
      EXPECT_LE(f.head<2>().cwiseAbs().maxCoeff(), mu * (f.z() - kFloor) + 1e-6) << legName(leg) << " step " << k;
    }
}

TEST(Nmpc, MinNormalForceKeepsEveryStanceFootLoaded) { expectFloorHolds<Nmpc>(3); }
TEST(ConvexMpcSparse, MinNormalForceKeepsEveryStanceFootLoaded) { expectFloorHolds<ConvexMpcSparse>(1); }

TEST(Nmpc, RepeatedRealTimeIterationsConvergeToTheSqpSolution) {
  const MpcProblem p = trotProblem(20, 0.025, 1.0);
  // Long SQP run: many iterations on the same problem.
  NmpcSettings settings;
  settings.sqp_iterations = 30;
  Nmpc converged(settings);
  converged.setProblem(p);
  ASSERT_EQ(converged.iterate(), MpcStatus::kOk);
  // Real-time iterations: one per call, the same problem set again each time (no time shift).
  Nmpc rti;
  for (int i = 0; i < 30; ++i) {
    rti.setProblem(p);
    ASSERT_EQ(rti.iterate(), MpcStatus::kOk);
  }
  for (int k = 0; k < p.horizon; ++k)
    EXPECT_LT((rti.forces()[k] - converged.forces()[k]).norm(), 1e-3) << "step " << k;
  // The converged iterate satisfies the nonlinear dynamics (multiple-shooting defects vanish).
  EXPECT_LT(converged.diagnostics().violation_after, 1e-6);
  SrbModel model(p.params);
  for (int k = 0; k < p.horizon; ++k) {
    const SrbState next = model.step(converged.states()[k], converged.forces()[k], p.feet_world[k], p.dt);
    EXPECT_LT(difference(next, converged.states()[k + 1]).norm(), 1e-6);
  }
}

TEST(Nmpc, PushesTowardsTheReference) {
  // Behind the reference velocity: the first step's forces push forward.
  MpcProblem p = trotProblem(24, 0.026, 1.0, 11);
  p.x0.velocity_world.x() = 0.5;
  Nmpc nmpc;
  nmpc.setProblem(p);
  ASSERT_EQ(nmpc.iterate(), MpcStatus::kOk);
  Vec3 total = Vec3::Zero();
  for (Leg leg : kAllLegs) total += nmpc.solution().forces_world[0].segment<3>(footBlock(leg));
  EXPECT_GT(total.x(), 1.0);
  // Rolled to the left: the plan rolls back (net moment about x negative).
  p = standProblem(20);
  p.x0.rotation = so3::exp(Vec3(0.1, 0, 0));
  nmpc.setProblem(p);
  ASSERT_EQ(nmpc.iterate(), MpcStatus::kOk);
  Vec3 moment = Vec3::Zero();
  for (Leg leg : kAllLegs)
    moment += (p.feet_world[0][legIndex(leg)] - p.x0.com_world).cross(nmpc.solution().forces_world[0].segment<3>(footBlock(leg)));
  EXPECT_LT(moment.x(), -0.5);
}

// On slippery ground the plan is the one of the slip weights: the same problem solved with
// slipped_ground equals it solved by an NMPC whose weights are the slip weights.
TEST(Nmpc, SlippedGroundPlansWithTheSlipWeights) {
  MpcProblem p = trotProblem(24, 0.026, 1.0, 11);
  p.x0.rotation = so3::exp(Vec3(0.05, -0.03, 0.0));
  p.x0.velocity_world.y() = 0.2;
  MpcProblem slipped = p;
  slipped.params.slipped_ground = true;
  NmpcSettings slip_as_weights;
  slip_as_weights.weights = slip_as_weights.slip_weights;

  Nmpc flagged, reweighted(slip_as_weights), quiet;
  flagged.setProblem(slipped);
  reweighted.setProblem(p);
  quiet.setProblem(p);
  ASSERT_EQ(flagged.iterate(), MpcStatus::kOk);
  ASSERT_EQ(reweighted.iterate(), MpcStatus::kOk);
  ASSERT_EQ(quiet.iterate(), MpcStatus::kOk);
  for (int k = 0; k < p.horizon; ++k)
    EXPECT_LT((flagged.solution().forces_world[k] - reweighted.solution().forces_world[k]).norm(), 1e-9) << k;
  EXPECT_GT((flagged.solution().forces_world[0] - quiet.solution().forces_world[0]).norm(), 1.0);
  // Warm-started updates (the plan shifted in time): the line search's cost and step stay the same too.
  for (int update = 1; update <= 3; ++update) {
    p.time += 0.002;
    slipped.time = p.time;
    flagged.setProblem(slipped);
    reweighted.setProblem(p);
    ASSERT_EQ(flagged.iterate(), MpcStatus::kOk);
    ASSERT_EQ(reweighted.iterate(), MpcStatus::kOk);
    const Nmpc::Diagnostics& a = flagged.diagnostics();
    const Nmpc::Diagnostics& b = reweighted.diagnostics();
    EXPECT_NEAR(a.cost_before, b.cost_before, 1e-9 * b.cost_before) << update;
    EXPECT_NEAR(a.cost_after, b.cost_after, 1e-9 * b.cost_after) << update;
    EXPECT_DOUBLE_EQ(a.alpha, b.alpha) << update;
    EXPECT_LT((flagged.solution().forces_world[0] - reweighted.solution().forces_world[0]).norm(), 1e-9) << update;
  }
}

TEST(Nmpc, WarmStartShiftsTheSolutionInTime) {
  MpcProblem p = trotProblem(20, 0.025, 1.0);
  Nmpc nmpc;
  nmpc.setProblem(p);
  for (int i = 0; i < 10; ++i) {
    nmpc.setProblem(p);
    ASSERT_EQ(nmpc.iterate(), MpcStatus::kOk);
  }
  const std::vector<Vec12> before = nmpc.forces();
  // The same motion one step later: the warm start is the old plan shifted by one step.
  MpcProblem later = p;
  later.time = p.time + p.dt;
  nmpc.setProblem(later);
  for (int k = 0; k + 1 < p.horizon; ++k) {
    for (Leg leg : kAllLegs) {
      if (!later.contacts[k][legIndex(leg)] || !p.contacts[k + 1][legIndex(leg)]) continue;
      EXPECT_LT((nmpc.forces()[k].segment<3>(footBlock(leg)) - before[k + 1].segment<3>(footBlock(leg))).norm(), 1e-9);
    }
  }
}

TEST(Nmpc, InvalidProblemsAreReportedAndGiveNoForces) {
  Nmpc nmpc;
  EXPECT_EQ(nmpc.iterate(), MpcStatus::kInvalidProblem);  // nothing set yet
  MpcProblem p = trotProblem(10, 0.025, 1.0);
  p.reference.pop_back();
  nmpc.setProblem(p);
  EXPECT_EQ(nmpc.iterate(), MpcStatus::kInvalidProblem);
  EXPECT_FALSE(nmpc.solution().valid());
  p = trotProblem(10, 0.025, 1.0);
  p.x0.velocity_world.x() = NAN;
  nmpc.setProblem(p);
  EXPECT_EQ(nmpc.iterate(), MpcStatus::kInvalidProblem);
  p = trotProblem(10, 0.025, 1.0);
  p.dt = 0.0;
  nmpc.setProblem(p);
  EXPECT_EQ(nmpc.iterate(), MpcStatus::kInvalidProblem);
  // A valid problem afterwards solves.
  nmpc.setProblem(trotProblem(10, 0.025, 1.0));
  EXPECT_EQ(nmpc.iterate(), MpcStatus::kOk);
  EXPECT_TRUE(nmpc.solution().valid());
}

TEST(Nmpc, AFailedQpGivesNoForces) {
  // A QP iteration limit of 1 cannot reach the tolerances: the failure is reported and
  // no forces leave the solver.
  NmpcSettings settings;
  settings.qp.max_iterations = 1;
  Nmpc nmpc(settings);
  nmpc.setProblem(trotProblem(20, 0.025, 1.0));
  EXPECT_EQ(nmpc.iterate(), MpcStatus::kQpFailed);
  EXPECT_FALSE(nmpc.solution().valid());
  EXPECT_TRUE(nmpc.solution().forces_world.empty());
}

// One update per control tick on an unchanged problem shape: no heap allocation once the first updates have
// sized everything (the real-time loop must not call malloc).
TEST(Nmpc, SteadyStateUpdatesAllocateNothing) {
#if QS_COUNT_MALLOC
  Nmpc nmpc;
  MpcProblem p = trotProblem(24, 0.026, 1.0);
  for (int i = 0; i < 30; ++i) {
    p.time += 0.002;
    p.x0.com_world.x() += 0.002;
    if (i == 5) {
      g_allocations = 0;
      g_counting = true;
    }
    nmpc.setProblem(p);
    ASSERT_EQ(nmpc.iterate(), MpcStatus::kOk);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations, 0);
#else
  GTEST_SKIP() << "malloc is owned by the sanitizer";
#endif
}

TEST(ConvexMpcSparse, EqualsTheCondensedDenseConvexMpc) {
  for (const MpcProblem& p : {trotProblem(20, 0.025, 1.0), standProblem(10), trotProblem(10, 0.026, 0.5, 5)}) {
    ConvexMpc dense;
    ConvexMpcSparse sparse;
    dense.setProblem(p);
    sparse.setProblem(p);
    ASSERT_EQ(dense.iterate(), MpcStatus::kOk);
    ASSERT_EQ(sparse.iterate(), MpcStatus::kOk);
    for (int k = 0; k < p.horizon; ++k)
      EXPECT_LT((dense.solution().forces_world[k] - sparse.solution().forces_world[k]).norm(), 1e-3) << "step " << k;
  }
}

}  // namespace
}  // namespace quietstep::mpc
