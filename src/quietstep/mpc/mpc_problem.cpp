#include "quietstep/mpc/mpc_problem.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace quietstep::mpc {

const char* toString(MpcStatus status) {
  switch (status) {
    case MpcStatus::kOk:
      return "ok";
    case MpcStatus::kNotSolved:
      return "not_solved";
    case MpcStatus::kQpFailed:
      return "qp_failed";
    case MpcStatus::kInvalidProblem:
      return "invalid_problem";
  }
  return "unknown";
}

Vec12 MpcSolution::forceAt(double t) const {
  if (forces_world.empty()) return Vec12::Zero();
  const int last = static_cast<int>(forces_world.size()) - 1;
  const double steps = std::floor((t - time) / dt);
  // A meaningless dt or time (NaN steps, which std::clamp would pass through) gets the first step.
  if (!(dt > 0.0) || std::isnan(steps)) return forces_world.front();
  // Clamp in double before the cast: a far-away t must not overflow the int.
  const int k = static_cast<int>(std::clamp(steps, 0.0, static_cast<double>(last)));
  return forces_world[k];
}

Eigen::Matrix<double, kPyramidRows, 3> frictionPyramid(double mu) {
  Eigen::Matrix<double, kPyramidRows, 3> G;
  G << 1, 0, mu,  //
      -1, 0, mu,  //
      0, 1, mu,   //
      0, -1, mu,  //
      0, 0, -1;
  return G;
}

Eigen::Matrix<double, kPyramidRows, 1> frictionPyramidBound(double f_max, double mu, double f_min) {
  Eigen::Matrix<double, kPyramidRows, 1> h;
  const double m = mu * f_min;
  h << m, m, m, m, -f_max;
  return h;
}

namespace {

bool isRotation(const Mat3& R) {
  return R.allFinite() && (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
         R.determinant() > 0.0;
}

bool isValidState(const SrbState& s) {
  return s.com_world.allFinite() && s.velocity_world.allFinite() && s.omega_body.allFinite() &&
         isRotation(s.rotation);
}

bool isSymmetricPositiveDefinite(const Mat3& M) {
  if (!M.allFinite()) return false;
  if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + M.cwiseAbs().maxCoeff())) return false;
  return Eigen::SelfAdjointEigenSolver<Mat3>(M, Eigen::EigenvaluesOnly).eigenvalues().minCoeff() > 0.0;
}

bool isValidParams(const SrbParams& p) {
  return std::isfinite(p.mass) && p.mass > 0.0 && isSymmetricPositiveDefinite(p.inertia_body) &&
         p.gravity_world.allFinite() && p.external_force_world.allFinite() && std::isfinite(p.friction_coefficient) &&
         p.friction_coefficient > 0.0 && std::isfinite(p.max_normal_force) && p.max_normal_force >= 0.0 &&
         std::isfinite(p.min_normal_force) && p.min_normal_force >= 0.0 && p.min_normal_force <= p.max_normal_force;
}

}  // namespace

bool isValidProblem(const MpcProblem& problem) {
  const int N = problem.horizon;
  if (N < 1 || !std::isfinite(problem.time) || !std::isfinite(problem.dt) || problem.dt <= 0.0) return false;
  const auto n = static_cast<std::size_t>(N);
  if (problem.reference.size() != n || problem.contacts.size() != n || problem.feet_world.size() != n) {
    return false;
  }
  if (!isValidState(problem.x0) || !isValidParams(problem.params)) return false;
  for (int k = 0; k < N; ++k) {
    if (!isValidState(problem.reference[k])) return false;
    for (const Vec3& foot : problem.feet_world[k]) {
      if (!foot.allFinite()) return false;
    }
  }
  return true;
}

}  // namespace quietstep::mpc
