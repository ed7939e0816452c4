#include "quietstep/mpc/mpc_problem.h"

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

Eigen::Matrix<double, kPyramidRows, 1> frictionPyramidBound(double f_max) {
  Eigen::Matrix<double, kPyramidRows, 1> h;
  h << 0, 0, 0, 0, -f_max;
  return h;
}

}  // namespace quietstep::mpc
