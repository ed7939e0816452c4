#pragma once
// Single-rigid-body model with full SO(3) orientation (the NMPC's model; paper,
// section "Nonlinear Model Predictive Control").
//
// State x = (p, R, v, omega): COM position (world), orientation (body -> world), COM
// velocity (world), angular velocity (body). Input: the 12 world-frame foot forces
// (FR, FL, RR, RL) acting at the contact points r_i (world).
//
// Continuous dynamics:
//   p' = v,   v' = sum f_i / m + g,   R' = R [omega]x,
//   I omega' = R^T sum (r_i - p) x f_i - omega x (I omega)
// Discrete step of length dt (the paper's explicit update):
//   p+ = p + v dt,   v+ = v + (sum f_i / m + g) dt,
//   R+ = R * E(omega dt),   E = third-order Taylor series of the matrix exponential
//        (projected back onto SO(3)), or the exact exponential (option),
//   omega+ = omega + dt I^{-1} (R^T sum (r_i - p) x f_i - omega x I omega).
// The projection is the polar factor of the polynomial (its nearest rotation, = U V^T of an
// SVD), in closed form: for phi = omega dt it is the rotation about phi by
// psi = atan2(|phi| (1 - |phi|^2/6), 1 - |phi|^2/2) = |phi| + |phi|^5/30 + O(|phi|^7), so the
// Taylor option errs by |phi|^5/30 in angle against the exact one (1.5e-6 rad at |phi| = 0.135,
// i.e. |omega| = 5.2 rad/s at dt = 0.026). Derivation and cost in srb_dynamics.h.
// With constant forces the velocity update is exact; the position update lags the parabola
// by a dt^2 / 2 per step (it uses the velocity at the start of the step).
//
// Tangent space: dx = (dp, dtheta, dv, domega) in R^12, with R <- R exp(dtheta) and the
// other components additive. linearize() gives dx+ = A dx + B du exactly to first order, for
// both options (the derivative of the projected update is exact, not approximated).
#include <array>

#include "quietstep/common/legs.h"
#include "quietstep/mpc/mpc_problem.h"

namespace quietstep::mpc {

using SrbTangent = Eigen::Matrix<double, 12, 1>;
using SrbMatrix = Eigen::Matrix<double, 12, 12>;
using FootPoints = std::array<Vec3, kNumLegs>;

// Tangent-space block offsets.
inline constexpr int kTanPos = 0, kTanRot = 3, kTanVel = 6, kTanOmega = 9;

struct SrbModelOptions {
  bool exact_exponential = false;  // false: the paper's third-order Taylor update
};

class SrbModel {
 public:
  SrbModel(SrbParams params, SrbModelOptions options = {});

  // One discrete step.
  SrbState step(const SrbState& x, const Vec12& forces_world, const FootPoints& feet_world, double dt) const;
  // Jacobians of step() in the tangent space: A = d x+ / d x, B = d x+ / d f, i.e. the derivative
  // of difference(step(x, f), step(retract(x, dx), f + df)) at dx = 0, df = 0.
  void linearize(const SrbState& x, const Vec12& forces_world, const FootPoints& feet_world, double dt, SrbMatrix& A,
                 SrbMatrix& B) const;

  // Continuous-time derivative (p', v', omega') and R' = R [omega]x, for reference integration.
  struct Derivative {
    Vec3 p_dot, v_dot, omega_dot;
    Mat3 R_dot;
  };
  Derivative continuous(const SrbState& x, const Vec12& forces_world, const FootPoints& feet_world) const;

  const SrbParams& params() const { return params_; }
  const SrbModelOptions& options() const { return options_; }

 private:
  SrbParams params_;
  SrbModelOptions options_;
  Mat3 inertia_inverse_;
};

// x ⊕ dx: (p + dp, R exp(dtheta), v + dv, omega + domega).
SrbState retract(const SrbState& x, const SrbTangent& dx);
// b ⊖ a: the dx with retract(a, dx) = b (dtheta = log(a.R^T b.R)).
SrbTangent difference(const SrbState& a, const SrbState& b);

}  // namespace quietstep::mpc
