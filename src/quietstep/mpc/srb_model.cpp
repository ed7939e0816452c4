#include "quietstep/mpc/srb_model.h"

#include <cmath>
#include <utility>

#include "quietstep/common/so3.h"
#include "quietstep/mpc/srb_dynamics.h"

namespace quietstep::mpc {
namespace {

// An orientation increment Q(phi) and its right Jacobian J: Q(phi + d) = Q(phi) exp(J d) + O(d^2).
struct Increment {
  Mat3 rotation;
  Mat3 right_jacobian;
};

// The projected Taylor increment (srb_dynamics.h) is the rotation about phi by psi(|phi|),
// psi = atan2(|phi| (1 - t/6), 1 - t/2), t = |phi|^2, so Q = I + alpha Phi + beta Phi^2 with
// alpha = sin(psi)/|phi|, beta = (1 - cos(psi))/t. Its right Jacobian, like J_r for the exact
// exponential, scales the axis by dpsi/d|phi| and acts on the orthogonal plane as
// alpha I - beta Phi; hence J = psi' I - beta Phi + gamma Phi^2 with gamma = (psi' - alpha)/t.
// All coefficients are rational in t and s = sqrt(1 - t^2/12 + t^3/36) and are written
// without cancellation (c, gamma) or division by |phi|: exact, branch-free, and smooth.
Increment taylorProjectedIncrement(const Vec3& phi) {
  const double t = phi.squaredNorm();
  const double a = 1.0 - t / 6.0;
  const double q = t / 36.0 - 1.0 / 12.0;
  const double s_squared = 1.0 + t * t * q;
  const double s = std::sqrt(s_squared);
  const double c = t * q / (s * (1.0 + s));                                         // (1 - 1/s) / t
  const double alpha = a / s;                                                       // sin(psi) / |phi|
  const double beta = 0.5 + c * (1.0 - 0.5 * t);                                    // (1 - cos(psi)) / t
  const double psi_rate = (1.0 + t * t / 12.0) / s_squared;                         // dpsi / d|phi|
  const double gamma = (1.0 / 6.0 + t / 12.0 - a * t * q / (1.0 + s)) / s_squared;  // (psi' - alpha)/t
  const Mat3 K = so3::hat(phi);
  const Mat3 K2 = srb_detail::hatSquared<double>(phi);
  return {Mat3::Identity() + alpha * K + beta * K2, psi_rate * Mat3::Identity() - beta * K + gamma * K2};
}

Increment exactIncrement(const Vec3& phi) { return {so3::exp(phi), so3::rightJacobian(phi)}; }

Vec3 forceSum(const Vec12& forces_world) {
  Vec3 sum = Vec3::Zero();
  for (int i = 0; i < kNumLegs; ++i) sum += forces_world.segment<3>(3 * i);
  return sum;
}

}  // namespace

SrbModel::SrbModel(SrbParams params, SrbModelOptions options)
    : params_(std::move(params)), options_(options), inertia_inverse_(params_.inertia_body.inverse()) {}

SrbState SrbModel::step(const SrbState& x, const Vec12& forces_world, const FootPoints& feet_world,
                        double dt) const {
  return srb_detail::toSrbState(srb_detail::step<double>(srb_detail::toGeneric<double>(x), forces_world,
                                                         feet_world, params_, inertia_inverse_, dt,
                                                         options_.exact_exponential));
}

// Blocks of d x+ / d(dx, du), dx = (dp, dtheta, dv, domega). Only the orientation and the omega
// rows differ from the identity / zero pattern of the explicit update:
//   dtheta+ = Q^T dtheta + J dt domega                     (R+ = R Q(omega dt))
//   domega+ = domega + dt I^-1 (R^T [F]x dp + [R^T tau]x dtheta
//             + ([I omega]x - [omega]x I) domega + sum_i R^T [r_i - p]x df_i)
// with F = sum f_i and tau = sum (r_i - p) x f_i (world): -p x F gives [F]x dp, and
// (R exp(dtheta))^T tau = R^T tau + [R^T tau]x dtheta to first order.
void SrbModel::linearize(const SrbState& x, const Vec12& forces_world, const FootPoints& feet_world,
                         double dt, SrbMatrix& A, SrbMatrix& B) const {
  const Vec3 phi = x.omega_body * dt;
  const Increment increment =
      options_.exact_exponential ? exactIncrement(phi) : taylorProjectedIncrement(phi);
  const Mat3& R = x.rotation;
  const Mat3 dt_inertia_inverse = dt * inertia_inverse_;
  const Mat3 dt_inertia_inverse_Rt = dt_inertia_inverse * R.transpose();
  const Vec3 torque_world = srb_detail::torqueAboutCom<double>(x.com_world, forces_world, feet_world);
  const Vec3 momentum_body = params_.inertia_body * x.omega_body;

  A.setIdentity();
  A.block<3, 3>(kTanPos, kTanVel).diagonal().setConstant(dt);
  A.block<3, 3>(kTanRot, kTanRot) = increment.rotation.transpose();
  A.block<3, 3>(kTanRot, kTanOmega) = dt * increment.right_jacobian;
  A.block<3, 3>(kTanOmega, kTanPos) = dt_inertia_inverse_Rt * so3::hat(forceSum(forces_world));
  A.block<3, 3>(kTanOmega, kTanRot) = dt_inertia_inverse * so3::hat(R.transpose() * torque_world);
  A.block<3, 3>(kTanOmega, kTanOmega) +=
      dt_inertia_inverse * (so3::hat(momentum_body) - so3::hat(x.omega_body) * params_.inertia_body);

  B.setZero();
  const double dt_over_mass = dt / params_.mass;
  for (int i = 0; i < kNumLegs; ++i) {
    B.block<3, 3>(kTanVel, 3 * i).diagonal().setConstant(dt_over_mass);
    B.block<3, 3>(kTanOmega, 3 * i) = dt_inertia_inverse_Rt * so3::hat(feet_world[i] - x.com_world);
  }
}

SrbModel::Derivative SrbModel::continuous(const SrbState& x, const Vec12& forces_world,
                                          const FootPoints& feet_world) const {
  const Vec3 torque_body =
      x.rotation.transpose() * srb_detail::torqueAboutCom<double>(x.com_world, forces_world, feet_world);
  const Vec3 momentum_body = params_.inertia_body * x.omega_body;
  Derivative d;
  d.p_dot = x.velocity_world;
  d.v_dot = forceSum(forces_world) / params_.mass + params_.freeAcceleration();
  d.omega_dot = inertia_inverse_ * (torque_body - x.omega_body.cross(momentum_body));
  d.R_dot = x.rotation * so3::hat(x.omega_body);
  return d;
}

SrbState retract(const SrbState& x, const SrbTangent& dx) {
  SrbState y;
  y.com_world = x.com_world + dx.segment<3>(kTanPos);
  y.rotation = x.rotation * so3::exp(dx.segment<3>(kTanRot));
  y.velocity_world = x.velocity_world + dx.segment<3>(kTanVel);
  y.omega_body = x.omega_body + dx.segment<3>(kTanOmega);
  return y;
}

SrbTangent difference(const SrbState& a, const SrbState& b) {
  SrbTangent d;
  d.segment<3>(kTanPos) = b.com_world - a.com_world;
  d.segment<3>(kTanRot) = so3::log(a.rotation.transpose() * b.rotation);
  d.segment<3>(kTanVel) = b.velocity_world - a.velocity_world;
  d.segment<3>(kTanOmega) = b.omega_body - a.omega_body;
  return d;
}

}  // namespace quietstep::mpc
