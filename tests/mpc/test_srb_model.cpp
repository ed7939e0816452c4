// Tests of the single-rigid-body model (srb_model.h) on Go1-like numbers: the analytic
// Jacobians against central finite differences and against Eigen AutoDiff through the
// templated step (srb_dynamics.h), the projection onto SO(3), the discrete step against a
// fine RK4 integration of the continuous model, retract/difference, and physical cases.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <unsupported/Eigen/AutoDiff>

#include "quietstep/common/so3.h"
#include "quietstep/mpc/srb_dynamics.h"
#include "quietstep/mpc/srb_model.h"

namespace quietstep::mpc {
namespace {

constexpr double kMass = 13.1;
constexpr double kGravity = 9.81;
constexpr double kWeight = kMass * kGravity;
constexpr double kComHeight = 0.30;
constexpr double kDt = 0.026;

using Jacobian = Eigen::Matrix<double, 12, 24>;  // [A B]

SrbParams go1Params() {
  SrbParams params;
  params.mass = kMass;
  params.inertia_body << 0.107, 0.002, -0.012,  //
      0.002, 0.38, 0.001,                       //
      -0.012, 0.001, 0.45;
  params.gravity_world = Vec3(0, 0, -kGravity);
  return params;
}

SrbModel go1Model(bool exact_exponential) { return SrbModel(go1Params(), {exact_exponential}); }

// A state, the foot forces and the contact points of one step.
struct Case {
  SrbState x;
  Vec12 forces_world = Vec12::Zero();
  FootPoints feet_world;
};

double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
Vec3 uniformVec3(std::mt19937& rng, double half_width) {
  return Vec3(uniform(rng, -half_width, half_width), uniform(rng, -half_width, half_width),
              uniform(rng, -half_width, half_width));
}
// Uniform on SO(3): a normalised 4D Gaussian is a uniform unit quaternion.
Mat3 randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Quat q(normal(rng), normal(rng), normal(rng), normal(rng));
  return q.normalized().toRotationMatrix();
}

// Feet at (+-0.19, +-0.13) about the COM on the ground; the stance pattern cycles through all
// four feet (m g / 4 each) and the two trot pairs (m g / 2 each), with horizontal components.
Case randomCase(std::mt19937& rng, int index) {
  Case c;
  c.x.com_world =
      Vec3(uniform(rng, -0.2, 0.2), uniform(rng, -0.2, 0.2), kComHeight + uniform(rng, -0.03, 0.03));
  c.x.rotation = randomRotation(rng);
  c.x.velocity_world = uniformVec3(rng, 1.0);
  c.x.omega_body = uniformVec3(rng, 3.0);
  const int pattern = index % 3;
  for (Leg leg : kAllLegs) {
    const int i = legIndex(leg);
    const Vec3 jitter(uniform(rng, -0.03, 0.03), uniform(rng, -0.03, 0.03), 0.0);
    c.feet_world[i] =
        Vec3(c.x.com_world.x() + 0.19 * frontSign(leg), c.x.com_world.y() + 0.13 * leftSign(leg), 0.0) +
        jitter;
    const bool pair_a = leg == Leg::FR || leg == Leg::RL;
    const bool stance = pattern == 0 || (pattern == 1) == pair_a;
    if (!stance) continue;
    const double fz = (pattern == 0 ? kWeight / 4 : kWeight / 2) * uniform(rng, 0.8, 1.2);
    c.forces_world.segment<3>(3 * i) = Vec3(uniform(rng, -0.3, 0.3) * fz, uniform(rng, -0.3, 0.3) * fz, fz);
  }
  return c;
}

std::vector<Case> jacobianCases() {
  std::mt19937 rng(20240611);
  std::vector<Case> cases;
  for (int k = 0; k < 30; ++k) cases.push_back(randomCase(rng, k));
  // Edge cases of the increment: at rest, a tiny rate, and |omega dt| = 0.2.
  cases.push_back(randomCase(rng, 0));
  cases.back().x.omega_body.setZero();
  cases.push_back(randomCase(rng, 1));
  cases.back().x.omega_body = Vec3(1e-7, -2e-7, 3e-7);
  cases.push_back(randomCase(rng, 2));
  cases.back().x.omega_body = Vec3(1.0, -2.0, 2.0).normalized() * (0.2 / kDt);
  return cases;
}

Jacobian analyticJacobian(const SrbModel& model, const Case& c) {
  SrbMatrix A, B;
  model.linearize(c.x, c.forces_world, c.feet_world, kDt, A, B);
  Jacobian J;
  J << A, B;
  return J;
}

// Central differences in the tangent space: columns 0..11 perturb the state by x ⊕ (+-h e_i),
// columns 12..23 the forces; each result is compared with step(x) through difference().
Jacobian finiteDifferenceJacobian(const SrbModel& model, const Case& c, double h) {
  const SrbState y0 = model.step(c.x, c.forces_world, c.feet_world, kDt);
  auto perturbed = [&](int column, double signed_h) {
    SrbTangent dx = SrbTangent::Zero();
    Vec12 forces = c.forces_world;
    if (column < 12)
      dx(column) = signed_h;
    else
      forces(column - 12) += signed_h;
    return difference(y0, model.step(retract(c.x, dx), forces, c.feet_world, kDt));
  };
  Jacobian J;
  for (int col = 0; col < 24; ++col) J.col(col) = (perturbed(col, h) - perturbed(col, -h)) / (2 * h);
  return J;
}

using AdDerivatives = Eigen::Matrix<double, 24, 1>;
using Ad = Eigen::AutoDiffScalar<AdDerivatives>;

// Forward-mode derivative of x ⊕ dx -> step(x ⊕ dx, f + df) at dx = 0, df = 0, through the same
// templated arithmetic that step() runs. The output orientation is read in the tangent space of
// step(x).R: dtheta+ = vee(R0+^T R+) to first order (R0+^T R+ = I + [dtheta+]x + O(2)).
Jacobian autoDiffJacobian(const SrbModel& model, const Case& c) {
  Eigen::Matrix<Ad, 12, 1> dx;
  srb_detail::Vec12T<Ad> forces;
  for (int i = 0; i < 12; ++i) {
    dx(i) = Ad(0.0, AdDerivatives::Unit(i));
    forces(i) = Ad(c.forces_world(i), AdDerivatives::Unit(12 + i));
  }
  const Mat3 inertia_inverse = model.params().inertia_body.inverse();
  const auto x = srb_detail::retract<Ad>(srb_detail::toGeneric<Ad>(c.x), dx);
  const auto y = srb_detail::step<Ad>(x, forces, c.feet_world, model.params(), inertia_inverse, kDt,
                                      model.options().exact_exponential);
  const Mat3 rotation0_next = model.step(c.x, c.forces_world, c.feet_world, kDt).rotation;
  const srb_detail::Vec3T<Ad> dtheta_next =
      srb_detail::vee<Ad>(rotation0_next.transpose().cast<Ad>() * y.rotation);
  Jacobian J;
  for (int k = 0; k < 3; ++k) {
    J.row(kTanPos + k) = y.com_world(k).derivatives().transpose();
    J.row(kTanRot + k) = dtheta_next(k).derivatives().transpose();
    J.row(kTanVel + k) = y.velocity_world(k).derivatives().transpose();
    J.row(kTanOmega + k) = y.omega_body(k).derivatives().transpose();
  }
  return J;
}

const char* blockName(int row_block, int col_block) {
  static const char* const names[4][8] = {
      {"p/p", "p/th", "p/v", "p/w", "p/f0", "p/f1", "p/f2", "p/f3"},
      {"th/p", "th/th", "th/v", "th/w", "th/f0", "th/f1", "th/f2", "th/f3"},
      {"v/p", "v/th", "v/v", "v/w", "v/f0", "v/f1", "v/f2", "v/f3"},
      {"w/p", "w/th", "w/v", "w/w", "w/f0", "w/f1", "w/f2", "w/f3"}};
  return names[row_block][col_block];
}

// Every 3x3 block of [A B] against the reference; returns the largest entry error.
double expectBlocksNear(const Jacobian& analytic, const Jacobian& reference, double tolerance,
                        int case_index) {
  double worst = 0.0;
  for (int rb = 0; rb < 4; ++rb) {
    for (int cb = 0; cb < 8; ++cb) {
      const double error = (analytic.block<3, 3>(3 * rb, 3 * cb) - reference.block<3, 3>(3 * rb, 3 * cb))
                               .cwiseAbs()
                               .maxCoeff();
      worst = std::max(worst, error);
      EXPECT_LE(error, tolerance) << "block " << blockName(rb, cb) << ", case " << case_index
                                  << "\nanalytic\n"
                                  << analytic.block<3, 3>(3 * rb, 3 * cb) << "\nreference\n"
                                  << reference.block<3, 3>(3 * rb, 3 * cb);
    }
  }
  return worst;
}

// --- Jacobians -------------------------------------------------------------------------------

class SrbModelJacobian : public ::testing::TestWithParam<bool> {};

// Central differences with h = 1e-5 err by h^2/6 |g'''| + eps |g| / h. Here |g'''| <~ 10 (the
// omega rows: dt I^-1 |R^T tau| with |tau| up to ~40 N m, and the curvature of exp/log) and
// |g| <~ 20 (omega+ in rad/s), so the error is <~ 2e-10 + 2e-10; 5e-9 leaves a margin of 10.
TEST_P(SrbModelJacobian, AllBlocksMatchCentralFiniteDifferences) {
  const SrbModel model = go1Model(GetParam());
  const auto cases = jacobianCases();
  double worst = 0.0;
  for (size_t k = 0; k < cases.size(); ++k) {
    const Jacobian fd = finiteDifferenceJacobian(model, cases[k], 1e-5);
    worst =
        std::max(worst, expectBlocksNear(analyticJacobian(model, cases[k]), fd, 5e-9, static_cast<int>(k)));
  }
  std::printf("[ info     ] %s: max |[A B] - FD| = %.2e\n", GetParam() ? "exact" : "taylor", worst);
}

// AutoDiff is exact to rounding, so the analytic Jacobian (in particular the derivative of the
// projected Taylor increment) must agree to rounding of O(1) entries.
TEST_P(SrbModelJacobian, AllBlocksMatchAutoDiff) {
  const SrbModel model = go1Model(GetParam());
  const auto cases = jacobianCases();
  double worst = 0.0;
  for (size_t k = 0; k < cases.size(); ++k) {
    const Jacobian ad = autoDiffJacobian(model, cases[k]);
    worst =
        std::max(worst, expectBlocksNear(analyticJacobian(model, cases[k]), ad, 1e-12, static_cast<int>(k)));
  }
  std::printf("[ info     ] %s: max |[A B] - AutoDiff| = %.2e\n", GetParam() ? "exact" : "taylor", worst);
}

// The rotation rows for |omega dt| from 0 to 0.5 against AutoDiff. The Taylor increment's
// coefficients are free of cancellation: rounding only. so3::rightJacobian (exact option) forms
// (1 - cos|phi|)/|phi|^2 directly above |phi| = 1e-6, which costs it ~eps/|phi| absolute (up to
// ~1e-11 in J just above the switch; harmless, but it bounds the agreement there).
TEST_P(SrbModelJacobian, OrientationRowsExactOverIncrementRange) {
  const SrbModel model = go1Model(GetParam());
  std::mt19937 rng(7);
  Case c = randomCase(rng, 1);
  const Vec3 axis = Vec3(0.3, -0.8, 0.5).normalized();
  const double eps = std::numeric_limits<double>::epsilon();
  for (double angle : {0.0, 1e-9, 9e-7, 1.1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 0.05, 0.1, 0.2, 0.5}) {
    c.x.omega_body = axis * (angle / kDt);
    const Jacobian analytic = analyticJacobian(model, c);
    const Jacobian ad = autoDiffJacobian(model, c);
    const double error = (analytic.middleRows<3>(kTanRot) - ad.middleRows<3>(kTanRot)).cwiseAbs().maxCoeff();
    const double cancellation = GetParam() && angle > 1e-6 ? kDt * 4 * eps / angle : 0.0;
    EXPECT_LE(error, 2e-15 + cancellation) << "|omega dt| = " << angle;
  }
}

INSTANTIATE_TEST_SUITE_P(Srb, SrbModelJacobian, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& param_info) {
                           return param_info.param ? "ExactExponential" : "TaylorProjected";
                         });

// --- The orientation increment -------------------------------------------------------------

Mat3 bruteForceTaylor3(const Vec3& phi) {
  const Mat3 K = so3::hat(phi);
  return Mat3::Identity() + K + K * K / 2.0 + K * K * K / 6.0;
}

// The closed-form projection is the polar factor U V^T of the third-order polynomial.
TEST(SrbModelIncrement, ProjectionIsTheNearestRotationOfTheTaylorPolynomial) {
  std::mt19937 rng(3);
  for (int k = 0; k < 200; ++k) {
    const Vec3 phi = uniformVec3(rng, 1.0) * (k % 2 == 0 ? 1.0 : 0.1);
    const Mat3 E = bruteForceTaylor3(phi);
    EXPECT_LE((srb_detail::expTaylor3<double>(phi) - E).cwiseAbs().maxCoeff(), 1e-15);
    const Eigen::JacobiSVD<Mat3> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Mat3 polar = svd.matrixU() * svd.matrixV().transpose();
    const Mat3 Q = srb_detail::expTaylor3Projected<double>(phi);
    EXPECT_LE((Q - polar).cwiseAbs().maxCoeff(), 2e-15) << phi.transpose();
    EXPECT_LE((Q.transpose() * Q - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_NEAR(Q.determinant(), 1.0, 1e-15);
  }
}

TEST(SrbModelIncrement, GenericExponentialMatchesSo3Exp) {
  std::mt19937 rng(4);
  for (double scale : {0.0, 1e-9, 1e-5, 5e-3, 1e-2, 0.1, 1.0, 3.0}) {
    const Vec3 phi = uniformVec3(rng, 1.0).normalized() * scale;
    EXPECT_LE((srb_detail::expExact<double>(phi) - so3::exp(phi)).cwiseAbs().maxCoeff(), 1e-15) << scale;
  }
}

// The projected update is the rotation about omega dt by psi = |phi| + |phi|^5/30 + O(|phi|^7):
// an O(|phi|^5) orientation error against the exact exponential (better than the O(|phi|^4) of
// the polynomial itself, whose error sits in the symmetric, non-rotation part).
TEST(SrbModelIncrement, TaylorUpdateErrorAgainstExactExponentialIsHigherOrder) {
  const Vec3 axis = Vec3(-0.4, 0.7, 0.6).normalized();
  double previous_rotation_error = 0.0, previous_polynomial_error = 0.0;
  for (double angle : {0.2, 0.1, 0.05, 0.025}) {
    const Vec3 phi = angle * axis;
    const double rotation_error =
        so3::log(srb_detail::expTaylor3Projected<double>(phi).transpose() * so3::exp(phi)).norm();
    const double polynomial_error = (srb_detail::expTaylor3<double>(phi) - so3::exp(phi)).norm();
    EXPECT_LE(rotation_error, std::pow(angle, 4));
    EXPECT_NEAR(rotation_error / std::pow(angle, 5), 1.0 / 30.0, 0.03 / 30.0) << angle;
    if (previous_rotation_error > 0.0) {
      EXPECT_NEAR(previous_rotation_error / rotation_error, 32.0, 1.0);
      EXPECT_NEAR(previous_polynomial_error / polynomial_error, 16.0, 0.5);
    }
    previous_rotation_error = rotation_error;
    previous_polynomial_error = polynomial_error;
  }
}

// The two options differ only in the orientation, by |omega dt|^5 / 30.
TEST(SrbModelIncrement, OptionsDifferOnlyInOrientation) {
  std::mt19937 rng(5);
  const SrbModel taylor = go1Model(false), exact = go1Model(true);
  for (int k = 0; k < 20; ++k) {
    const Case c = randomCase(rng, k);
    const SrbState a = taylor.step(c.x, c.forces_world, c.feet_world, kDt);
    const SrbState b = exact.step(c.x, c.forces_world, c.feet_world, kDt);
    EXPECT_EQ(a.com_world, b.com_world);
    EXPECT_EQ(a.velocity_world, b.velocity_world);
    EXPECT_EQ(a.omega_body, b.omega_body);
    const double angle = (c.x.omega_body * kDt).norm();
    EXPECT_NEAR(so3::log(a.rotation.transpose() * b.rotation).norm(), std::pow(angle, 5) / 30.0,
                0.02 * std::pow(angle, 5) / 30.0 + 1e-15);
  }
}

// --- Discrete step against the continuous model ---------------------------------------------

SrbState advance(const SrbState& x, const SrbModel::Derivative& d, double h) {
  SrbState y;
  y.com_world = x.com_world + h * d.p_dot;
  y.rotation = x.rotation + h * d.R_dot;
  y.velocity_world = x.velocity_world + h * d.v_dot;
  y.omega_body = x.omega_body + h * d.omega_dot;
  return y;
}

SrbModel::Derivative rk4Slope(const SrbModel::Derivative& k1, const SrbModel::Derivative& k2,
                              const SrbModel::Derivative& k3, const SrbModel::Derivative& k4) {
  SrbModel::Derivative d;
  d.p_dot = (k1.p_dot + 2 * k2.p_dot + 2 * k3.p_dot + k4.p_dot) / 6;
  d.R_dot = (k1.R_dot + 2 * k2.R_dot + 2 * k3.R_dot + k4.R_dot) / 6;
  d.v_dot = (k1.v_dot + 2 * k2.v_dot + 2 * k3.v_dot + k4.v_dot) / 6;
  d.omega_dot = (k1.omega_dot + 2 * k2.omega_dot + 2 * k3.omega_dot + k4.omega_dot) / 6;
  return d;
}

// Classical RK4 on (p, R as a 3x3 matrix, v, omega) with constant forces and fixed feet. Its
// error, O((omega h)^4) per unit time with h = duration / substeps, is ~1e-17 here.
SrbState integrateRk4(const SrbModel& model, SrbState x, const Case& c, double duration, int substeps) {
  const double h = duration / substeps;
  auto f = [&](const SrbState& s) { return model.continuous(s, c.forces_world, c.feet_world); };
  for (int n = 0; n < substeps; ++n) {
    const auto k1 = f(x);
    const auto k2 = f(advance(x, k1, h / 2));
    const auto k3 = f(advance(x, k2, h / 2));
    const auto k4 = f(advance(x, k3, h));
    x = advance(x, rk4Slope(k1, k2, k3, k4), h);
  }
  return x;
}

struct StepErrors {
  double position, orientation, velocity, omega;
};

StepErrors oneStepErrors(const SrbModel& model, const Case& c, double dt) {
  const SrbState discrete = model.step(c.x, c.forces_world, c.feet_world, dt);
  const SrbState reference = integrateRk4(model, c.x, c, dt, 1000);
  return {(discrete.com_world - reference.com_world).norm(),
          so3::log(reference.rotation.transpose() * discrete.rotation).norm(),
          (discrete.velocity_world - reference.velocity_world).norm(),
          (discrete.omega_body - reference.omega_body).norm()};
}

// Explicit Euler: the local error is O(dt^2), so halving dt divides it by ~4. The position error
// is exactly |a| dt^2 / 2 (the acceleration is constant with constant forces), and for the same
// reason the velocity update is exact. The orientation and omega errors carry O(dt^3) terms
// that are not small at dt = 26 ms with these rates (|omega dot| up to ~50 rad/s^2), so the
// observed order log2(e(h) / e(h/2)) is checked to approach 2: within 0.25 from dt, within
// 0.15 from dt/2 (observed: 1.83..2.21 and 1.92..2.11).
double observedOrder(double error, double error_half_step) { return std::log2(error / error_half_step); }

TEST(SrbModelAccuracy, OneStepErrorAgainstRk4ScalesWithDtSquared) {
  std::mt19937 rng(11);
  for (bool exact : {false, true}) {
    const SrbModel model = go1Model(exact);
    for (int k = 0; k < 6; ++k) {
      Case c = randomCase(rng, k);
      c.x.rotation = so3::exp(uniformVec3(rng, 0.3));  // near upright, like a walking robot
      const StepErrors full = oneStepErrors(model, c, kDt);
      const StepErrors half = oneStepErrors(model, c, kDt / 2);
      const StepErrors quarter = oneStepErrors(model, c, kDt / 4);
      const Vec3 accel = model.continuous(c.x, c.forces_world, c.feet_world).v_dot;
      EXPECT_NEAR(full.position, 0.5 * accel.norm() * kDt * kDt, 1e-14);
      EXPECT_NEAR(full.position / half.position, 4.0, 1e-6);
      EXPECT_NEAR(observedOrder(full.orientation, half.orientation), 2.0, 0.25) << "case " << k;
      EXPECT_NEAR(observedOrder(half.orientation, quarter.orientation), 2.0, 0.15) << "case " << k;
      EXPECT_NEAR(observedOrder(full.omega, half.omega), 2.0, 0.25) << "case " << k;
      EXPECT_NEAR(observedOrder(half.omega, quarter.omega), 2.0, 0.15) << "case " << k;
      EXPECT_LE(full.velocity, 1e-13);
    }
  }
}

// The step is the explicit Euler update of continuous(): its rates are the derivatives.
TEST(SrbModelAccuracy, StepRatesEqualContinuousDerivatives) {
  std::mt19937 rng(12);
  const SrbModel model = go1Model(true);
  for (int k = 0; k < 10; ++k) {
    const Case c = randomCase(rng, k);
    const SrbState y = model.step(c.x, c.forces_world, c.feet_world, kDt);
    const SrbModel::Derivative d = model.continuous(c.x, c.forces_world, c.feet_world);
    EXPECT_LE(((y.com_world - c.x.com_world) / kDt - d.p_dot).norm(), 1e-12);
    EXPECT_LE(((y.velocity_world - c.x.velocity_world) / kDt - d.v_dot).norm(), 1e-12);
    EXPECT_LE(((y.omega_body - c.x.omega_body) / kDt - d.omega_dot).norm(), 1e-12);
    EXPECT_LE((d.R_dot - c.x.rotation * so3::hat(c.x.omega_body)).norm(), 1e-15);
    EXPECT_LE((so3::log(c.x.rotation.transpose() * y.rotation) - c.x.omega_body * kDt).norm(), 1e-14);
  }
}

// --- retract / difference --------------------------------------------------------------------

TEST(SrbModelManifold, DifferenceInvertsRetract) {
  std::mt19937 rng(21);
  for (int k = 0; k < 200; ++k) {
    const SrbState a = randomCase(rng, k).x;
    SrbTangent d;
    d << uniformVec3(rng, 0.5), uniformVec3(rng, 1.0).normalized() * uniform(rng, 0.0, 3.0),
        uniformVec3(rng, 2.0), uniformVec3(rng, 3.0);
    EXPECT_LE((difference(a, retract(a, d)) - d).cwiseAbs().maxCoeff(), 1e-13);
    const SrbState b = randomCase(rng, k).x;
    const SrbState b_again = retract(a, difference(a, b));
    EXPECT_LE((b_again.rotation - b.rotation).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LE((b_again.com_world - b.com_world).norm(), 1e-15);
    EXPECT_LE(difference(a, a).cwiseAbs().maxCoeff(), 1e-15);
  }
}

// The projected increment is orthonormal to rounding, so R only collects rounding errors (a
// random walk): far below 1e-12 after 10 000 steps. The bare polynomial (det = s^2 < 1) would
// shrink R visibly.
TEST(SrbModelManifold, RotationStaysOrthonormalOverManySteps) {
  std::mt19937 rng(22);
  const SrbModel model = go1Model(false);
  Case c = randomCase(rng, 0);
  Mat3 polynomial_only = c.x.rotation;
  for (int n = 0; n < 10000; ++n) {
    c.x.omega_body = uniformVec3(rng, 3.0);  // a fresh rate every step, so the axes keep changing
    polynomial_only = polynomial_only * srb_detail::expTaylor3<double>(c.x.omega_body * kDt);
    c.x = model.step(c.x, c.forces_world, c.feet_world, kDt);
    c.x.com_world = Vec3(0, 0, kComHeight);  // keep the lever arms bounded
    c.x.velocity_world.setZero();
  }
  const double drift = (c.x.rotation.transpose() * c.x.rotation - Mat3::Identity()).cwiseAbs().maxCoeff();
  std::printf("[ info     ] |R^T R - I| after 10000 steps: %.2e (unprojected polynomial: %.2e)\n", drift,
              (polynomial_only.transpose() * polynomial_only - Mat3::Identity()).cwiseAbs().maxCoeff());
  EXPECT_LT(drift, 1e-12);
  EXPECT_GT((polynomial_only.transpose() * polynomial_only - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-6);
}

// --- Physical sanity -------------------------------------------------------------------------

// Four feet symmetric about the COM carrying m g / 4 each: no net force, no net torque.
TEST(SrbModelPhysics, SymmetricStanceIsAnEquilibrium) {
  for (bool exact : {false, true}) {
    const SrbModel model = go1Model(exact);
    for (const Mat3& rotation :
         {Mat3(Mat3::Identity()), so3::rotationZ(0.7), so3::exp(Vec3(0.1, -0.2, 1.0))}) {
      Case c;
      c.x.com_world = Vec3(0.05, -0.02, kComHeight);
      c.x.rotation = rotation;
      for (Leg leg : kAllLegs) {
        const int i = legIndex(leg);
        c.feet_world[i] = c.x.com_world + Vec3(0.19 * frontSign(leg), 0.13 * leftSign(leg), -kComHeight);
        c.forces_world.segment<3>(3 * i) = Vec3(0, 0, kWeight / 4);
      }
      SrbState x = c.x;
      for (int n = 0; n < 100; ++n) x = model.step(x, c.forces_world, c.feet_world, kDt);
      EXPECT_LE((x.com_world - c.x.com_world).norm(), 1e-13);
      EXPECT_LE(x.velocity_world.norm(), 1e-13);
      EXPECT_LE((x.rotation - c.x.rotation).cwiseAbs().maxCoeff(), 1e-13);
      EXPECT_LE(x.omega_body.norm(), 1e-13);
    }
  }
}

// omega along a principal axis of I: omega x I omega = 0, so with no torque omega stays put
// and the orientation turns steadily about that axis.
TEST(SrbModelPhysics, TorqueFreeSpinAboutPrincipalAxisIsSteady) {
  const SrbParams params = go1Params();
  const Eigen::SelfAdjointEigenSolver<Mat3> eigen(params.inertia_body);
  for (bool exact : {false, true}) {
    const SrbModel model = go1Model(exact);
    for (int axis = 0; axis < 3; ++axis) {
      Case c;  // no forces: free flight
      c.x.rotation = so3::exp(Vec3(0.2, 0.1, -0.3));
      c.x.omega_body = 3.0 * eigen.eigenvectors().col(axis);
      for (Leg leg : kAllLegs) c.feet_world[legIndex(leg)] = Vec3::Zero();
      SrbState x = c.x;
      const int steps = 100;
      for (int n = 0; n < steps; ++n) x = model.step(x, c.forces_world, c.feet_world, kDt);
      EXPECT_LE((x.omega_body - c.x.omega_body).norm(), 1e-12) << "axis " << axis;
      // Exact: R0 exp(N omega dt). Taylor: each step turns by psi = |phi| + |phi|^5/30 instead.
      const double angle_step = 3.0 * kDt;
      const double psi =
          exact ? angle_step
                : std::atan2(angle_step * (1 - angle_step * angle_step / 6), 1 - angle_step * angle_step / 2);
      const Mat3 expected = c.x.rotation * so3::exp(c.x.omega_body.normalized() * psi * steps);
      EXPECT_LE((x.rotation - expected).cwiseAbs().maxCoeff(), 1e-12) << "axis " << axis;
    }
  }
}

// Gravity only: v_k = v0 + g t_k exactly. The explicit position update uses the velocity at the
// start of each step, so p_k = p0 + v0 t_k + g t_k (t_k - dt) / 2: the parabola
// p0 + v0 t + g t^2 / 2 less the first-order lag g dt t_k / 2, which the continuous model (RK4)
// does not have.
TEST(SrbModelPhysics, FreeFallFollowsTheExplicitUpdate) {
  const SrbModel model = go1Model(false);
  Case c;
  c.x.com_world = Vec3(0.1, -0.2, 0.3);
  c.x.velocity_world = Vec3(0.5, 0.2, 1.0);
  c.x.omega_body = Vec3(0.5, -1.0, 0.3);
  for (Leg leg : kAllLegs) c.feet_world[legIndex(leg)] = Vec3::Zero();
  const Vec3 g = go1Params().gravity_world;
  SrbState x = c.x;
  for (int k = 1; k <= 40; ++k) {
    x = model.step(x, c.forces_world, c.feet_world, kDt);
    const double t = k * kDt;
    EXPECT_LE((x.velocity_world - (c.x.velocity_world + g * t)).norm(), 1e-13) << k;
    EXPECT_LE((x.com_world - (c.x.com_world + c.x.velocity_world * t + 0.5 * g * t * (t - kDt))).norm(),
              1e-13)
        << k;
  }
  const double t = 40 * kDt;
  const SrbState continuous = integrateRk4(model, c.x, c, t, 1000);
  EXPECT_LE((continuous.com_world - (c.x.com_world + c.x.velocity_world * t + 0.5 * g * t * t)).norm(),
            1e-12);
  EXPECT_LE((continuous.velocity_world - (c.x.velocity_world + g * t)).norm(), 1e-12);
}

}  // namespace
}  // namespace quietstep::mpc
