#pragma once
// Internal to the convex MPC (ConvexMpc and its tests): the 13-state linear model,
// its exact discretisation and the condensed QP. Not a public API.
//
// State x = [Theta (roll, pitch, yaw), p_world (COM), omega_world, v_world, 1]. The
// 13th state is the constant 1 that multiplies the gravity column of A, so gravity
// is an affine term folded into the linear model (the MIT code stores g itself as
// the 13th state with a unit column; the two are equivalent, ours keeps the whole
// gravity vector).
//
// ConvexMpc::iterate() outcomes: kInvalidProblem when isValidProblem() fails (checked in
// setProblem), kQpFailed when the solver does not report kSolved, kOk otherwise. On any
// failure forces_world and predicted are cleared, so no earlier forces pass for a solution.
// A horizon with no stance foot at all has nothing to decide: kOk, zero forces and the
// ballistic prediction, without calling the QP solver (qp_iterations = 0).
#include <array>
#include <vector>

#include "quietstep/mpc/convex_mpc.h"
#include "quietstep/qp/dense_qp.h"

namespace quietstep::mpc::cmpc {

inline constexpr int kNx = 13;  // states
inline constexpr int kNu = 12;  // world-frame foot forces, 3 per leg (FR, FL, RR, RL)
// First index of each block of the state vector.
inline constexpr int kTheta = 0;
inline constexpr int kPos = 3;
inline constexpr int kOmega = 6;
inline constexpr int kVel = 9;
inline constexpr int kOne = 12;

using Vec13 = Eigen::Matrix<double, kNx, 1>;
using Mat13 = Eigen::Matrix<double, kNx, kNx>;
using Mat13x12 = Eigen::Matrix<double, kNx, kNu>;
using FeetWorld = std::array<Vec3, kNumLegs>;

// angle + 2 pi k closest to `near`.
double unwrapAngle(double angle, double near);
// State vector of s; its yaw is unwrapped to be continuous with yaw_near.
Vec13 stateVector(const SrbState& s, double yaw_near);
// Inverse of stateVector (rotation from the Z-Y-X Euler angles).
SrbState srbState(const Vec13& x);

// Continuous model x' = A x + B u linearised about the yaw `yaw` (small roll, pitch).
Mat13 continuousA(double yaw, const Vec3& gravity_world);
// lever_world[i]: foot i minus the COM (world).
Mat13x12 continuousB(double yaw, double mass, const Mat3& inertia_body, const FeetWorld& lever_world);

// Exact zero-order-hold discretisation over dt: A_d = exp(A dt) and
// input_gain = int_0^dt exp(A s) ds, both read off exp([[A, I], [0, 0]] dt). For any
// B, B_d = input_gain * B is the top-right block of exp([[A, B], [0, 0]] dt), so one
// matrix exponential serves every step of the horizon.
void discretise(const Mat13& A, double dt, Mat13& A_d, Mat13& input_gain);

// The discrete model of one problem: x_{k+1} = A_d x_k + B_d[k] u_k, k = 0..N-1.
struct LinearModel {
  Vec13 x0 = Vec13::Zero();
  std::vector<Vec13> x_ref;       // N, reference of x_{k+1}
  Mat13 A_d = Mat13::Identity();  // the same for every step (depends on the current yaw only)
  std::vector<Mat13x12> B_d;      // N, varies with the lever arms
};
// Builds the model of a problem that passed validation. The lever arms of step k are
// taken about the midpoint of the step's reference COM segment (x0 for the start of
// step 0, reference[k-1] for k >= 1, reference[k] at the end): the force is held over
// the step while the body moves.
void buildLinearModel(const MpcProblem& problem, LinearModel& model);

// Decision variables: the 3 forces of each stance foot at each step, step-major.
struct ForceLayout {
  std::vector<int> step_offset;                   // N + 1; step k owns [step_offset[k], step_offset[k+1])
  std::vector<std::array<int, kNumLegs>> column;  // N; first column of a leg, -1 in swing
  void build(const gait::ContactTable& contacts);
  int numVariables() const { return step_offset.empty() ? 0 : step_offset.back(); }
  int stepVariables(int k) const { return step_offset[k + 1] - step_offset[k]; }
};

// X = A_qp x0 + B_qp U (X stacks x_1..x_N) and the cost
//   sum_k |x_{k+1} - x_ref,k|^2_Q + alpha |u_k|^2 = 1/2 U^T H U + g^T U + constant.
struct CondensedQp {
  MatX A_qp;  // 13 N x 13, block r = A_d^(r+1)
  MatX B_qp;  // 13 N x n, block (r, c) = A_d^(r-c) B_d[c] (stance columns), zero above the diagonal
  // The QP handed to the solver: H (n x n) and g (n) from condense(), the rows from
  // buildForceConstraints().
  qp::DenseQp dense;
  double constant = 0.0;  // the cost at U = 0
  // Workspaces of the recursions.
  std::vector<Mat13> cost_to_go;  // W_c = sum_{r >= c} (A_d^(r-c))^T Q A_d^(r-c)
  std::vector<Vec13> free_error;  // e_r = A_d^(r+1) x0 - x_ref,r
  MatX B_stance;                  // 13 x n: B_d[c] restricted to the stance columns
  MatX WB;                        // 13 x n: W_c B_stance,c
};
// Condenses in O(N^2) block products: H block (c1 <= c2) = (A_d^(c2-c1) B_c1)^T W_c2 B_c2,
// g block c = 2 B_c^T lambda_c with lambda_c = Q e_c + A_d^T lambda_{c+1} (e: free-response error).
void condense(const LinearModel& model, const ForceLayout& layout, const Vec13& q_diag, double alpha,
              CondensedQp& qp);

// Rows A_in U >= b_in per stance foot: mu f_z +- f_x >= 0, mu f_z +- f_y >= 0 and
// -f_z >= -f_max. f_z >= 0 follows from the pyramid (mu > 0), so it has no row of its
// own: a redundant row would only add degeneracy to the dual active-set method.
inline constexpr int kRowsPerFoot = kPyramidRows;
// Also sets the (empty) equality rows.
void buildForceConstraints(const ForceLayout& layout, double mu, double f_max, double f_min, qp::DenseQp& dense);

// The state weights as the 13-diagonal of Q (0 on the constant state).
Vec13 stateWeightDiagonal(const ConvexMpcSettings& weights);

}  // namespace quietstep::mpc::cmpc
