#pragma once
// Internal: the discrete single-rigid-body step of srb_model.h written once on a generic
// scalar, so that SrbModel::step() (double) and the AutoDiff reference of the tests run
// the same arithmetic. Include only from srb_model.cpp and tests: it is template-heavy.
//
// Orientation increment of the Taylor option. For Phi = hat(phi), t = |phi|^2, a skew
// matrix has Phi^3 = -t Phi, so the third-order polynomial is
//   E = I + Phi + Phi^2/2 + Phi^3/6 = I + (1 - t/6) Phi + Phi^2/2.
// E is normal (it is a polynomial in Phi): it keeps the axis phi (eigenvalue 1) and scales
// the plane orthogonal to phi by s = sqrt(1 - t^2/12 + t^3/36) > 0. Its polar factor, the
// nearest rotation in the Frobenius norm (what an SVD U V^T would give), is therefore
//   Q = E (E^T E)^(-1/2) = E (I + c Phi^2),   c = (1 - 1/s) / t = t q / (s (1 + s)),
// with q = t/36 - 1/12. The second form of c is free of cancellation and of any division
// by t (only t = phi.phi enters, never |phi|), so Q is smooth and branch-free, including at
// phi = 0, which AutoDiff needs. Q is the rotation about phi by
//   psi = atan2(|phi| (1 - t/6), 1 - t/2) = |phi| + |phi|^5/30 + O(|phi|^7),
// i.e. the projected update errs by |phi|^5/30 in angle against the exact exponential.
// Cost: one 3x3 product, a square root and a division (a few tens of nanoseconds).
#include <Eigen/Core>

#include "quietstep/mpc/srb_model.h"

namespace quietstep::mpc::srb_detail {

template <typename S>
using Vec3T = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Mat3T = Eigen::Matrix<S, 3, 3>;
template <typename S>
using Vec12T = Eigen::Matrix<S, 12, 1>;

// SrbState on a generic scalar (same frames as SrbState).
template <typename S>
struct SrbStateT {
  Vec3T<S> com_world;
  Mat3T<S> rotation;  // body -> world
  Vec3T<S> velocity_world;
  Vec3T<S> omega_body;
};

template <typename S>
Mat3T<S> hat(const Vec3T<S>& v) {
  Mat3T<S> m;
  m << S(0), -v.z(), v.y(), v.z(), S(0), -v.x(), -v.y(), v.x(), S(0);
  return m;
}

template <typename S>
Vec3T<S> vee(const Mat3T<S>& m) {
  return Vec3T<S>(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1)) * 0.5;
}

// (hat(phi))^2 = phi phi^T - |phi|^2 I, without the matrix product.
template <typename S>
Mat3T<S> hatSquared(const Vec3T<S>& phi) {
  return phi * phi.transpose() - Mat3T<S>::Identity() * phi.squaredNorm();
}

// Exact exponential (Rodrigues). Below |phi| = 1e-2 the coefficients come from their
// series in t = |phi|^2, accurate to ~1e-16 there and exactly differentiable at phi = 0
// (no |phi| involved). Agrees with so3::exp to rounding (tested).
template <typename S>
Mat3T<S> expExact(const Vec3T<S>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const S t = phi.squaredNorm();
  S sin_over_angle, one_minus_cos_over_t;
  if (t < 1e-4) {
    sin_over_angle = 1.0 - t / 6.0 + t * t / 120.0 - t * t * t / 5040.0;
    one_minus_cos_over_t = 0.5 - t / 24.0 + t * t / 720.0 - t * t * t / 40320.0;
  } else {
    const S angle = sqrt(t);
    sin_over_angle = sin(angle) / angle;
    one_minus_cos_over_t = (1.0 - cos(angle)) / t;
  }
  return Mat3T<S>::Identity() + hat(phi) * sin_over_angle + hatSquared(phi) * one_minus_cos_over_t;
}

// The third-order Taylor polynomial of exp(hat(phi)) (not a rotation).
template <typename S>
Mat3T<S> expTaylor3(const Vec3T<S>& phi) {
  const S t = phi.squaredNorm();
  return Mat3T<S>::Identity() + hat(phi) * (1.0 - t / 6.0) + hatSquared(phi) * 0.5;
}

// expTaylor3 projected onto SO(3): its polar factor (see the top of this file).
template <typename S>
Mat3T<S> expTaylor3Projected(const Vec3T<S>& phi) {
  using std::sqrt;
  const S t = phi.squaredNorm();
  const S q = t / 36.0 - 1.0 / 12.0;
  const S s = sqrt(1.0 + t * t * q);
  const S c = t * q / (s * (1.0 + s));
  return expTaylor3(phi) * (Mat3T<S>::Identity() + hatSquared(phi) * c);
}

template <typename S>
Mat3T<S> rotationIncrement(const Vec3T<S>& phi, bool exact_exponential) {
  return exact_exponential ? expExact(phi) : expTaylor3Projected(phi);
}

// Sum over the feet of (r_i - p) x f_i, world frame.
template <typename S>
Vec3T<S> torqueAboutCom(const Vec3T<S>& com_world, const Vec12T<S>& forces_world,
                        const FootPoints& feet_world) {
  Vec3T<S> torque_world = Vec3T<S>::Zero();
  for (int i = 0; i < kNumLegs; ++i) {
    const Vec3T<S> lever_world = feet_world[i].template cast<S>() - com_world;
    torque_world += lever_world.cross(forces_world.template segment<3>(3 * i));
  }
  return torque_world;
}

// The explicit discrete step of srb_model.h: every right-hand side uses the current state.
template <typename S>
SrbStateT<S> step(const SrbStateT<S>& x, const Vec12T<S>& forces_world, const FootPoints& feet_world,
                  const SrbParams& params, const Mat3& inertia_inverse, double dt, bool exact_exponential) {
  Vec3T<S> force_sum_world = Vec3T<S>::Zero();
  for (int i = 0; i < kNumLegs; ++i) force_sum_world += forces_world.template segment<3>(3 * i);
  const Vec3T<S> accel_world = force_sum_world / params.mass + params.freeAcceleration().template cast<S>();

  const Vec3T<S> torque_body = x.rotation.transpose() * torqueAboutCom(x.com_world, forces_world, feet_world);
  const Vec3T<S> momentum_body = params.inertia_body.template cast<S>() * x.omega_body;
  const Vec3T<S> omega_dot_body =
      inertia_inverse.template cast<S>() * (torque_body - x.omega_body.cross(momentum_body));

  SrbStateT<S> next;
  next.com_world = x.com_world + x.velocity_world * dt;
  next.velocity_world = x.velocity_world + accel_world * dt;
  next.rotation = x.rotation * rotationIncrement<S>(x.omega_body * dt, exact_exponential);
  next.omega_body = x.omega_body + omega_dot_body * dt;
  return next;
}

// x ⊕ dx of srb_model.h, dx = (dp, dtheta, dv, domega).
template <typename S>
SrbStateT<S> retract(const SrbStateT<S>& x, const Eigen::Matrix<S, 12, 1>& dx) {
  SrbStateT<S> y;
  y.com_world = x.com_world + dx.template segment<3>(kTanPos);
  y.rotation = x.rotation * expExact<S>(dx.template segment<3>(kTanRot));
  y.velocity_world = x.velocity_world + dx.template segment<3>(kTanVel);
  y.omega_body = x.omega_body + dx.template segment<3>(kTanOmega);
  return y;
}

template <typename S>
SrbStateT<S> toGeneric(const SrbState& x) {
  return {x.com_world.cast<S>(), x.rotation.cast<S>(), x.velocity_world.cast<S>(), x.omega_body.cast<S>()};
}

inline SrbState toSrbState(const SrbStateT<double>& x) {
  SrbState y;
  y.com_world = x.com_world;
  y.rotation = x.rotation;
  y.velocity_world = x.velocity_world;
  y.omega_body = x.omega_body;
  return y;
}

}  // namespace quietstep::mpc::srb_detail
