#pragma once
// The MPC problem handed to every MpcSolver: a single rigid body (the whole robot,
// lumped at its centre of mass) driven by the four foot forces over a horizon of
// N steps of dt, with a contact schedule and the planned foot positions.
#include <array>
#include <vector>

#include "quietstep/common/legs.h"
#include "quietstep/common/types.h"
#include "quietstep/gait/gait_schedule.h"

namespace quietstep::mpc {

// State of the single rigid body. Position and velocity are of the COM.
struct SrbState {
  Vec3 com_world = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();  // body -> world
  Vec3 velocity_world = Vec3::Zero();
  Vec3 omega_body = Vec3::Zero();
};

struct SrbParams {
  double mass = 13.1;                     // kg (whole robot)
  Mat3 inertia_body = Mat3::Identity();   // about the COM, body axes (composite, at the nominal pose)
  Vec3 gravity_world = Vec3(0, 0, -9.81);
  // N at the COM, constant over the horizon: a force the feet do not make (the handler's drag, from
  // the disturbance observer, estimation/disturbance_observer.h).
  Vec3 external_force_world = Vec3::Zero();
  double friction_coefficient = 0.4;      // mu of the pyramid |f_x|, |f_y| <= mu f_z
  // A foot has slipped where the ground is clearly less grippy than the profile assumed
  // (estimation/friction_estimator.h slippery()): the NMPC plans with its slip_weights.
  bool slipped_ground = false;
  double max_normal_force = 150.0;        // N, per foot in stance
  // N, per foot in stance: an unloaded stance foot is held only by the leg, and on a stair nosing
  // it slides off; imposed as |f_x|, |f_y| <= mu (f_z - f_min) (the pyramid shifted up by f_min).
  double min_normal_force = 0.0;

  // The COM's acceleration with no foot force: gravity and the external force.
  Vec3 freeAcceleration() const { return gravity_world + external_force_world / mass; }
};

struct MpcProblem {
  double time = 0.0;  // s, time of x0 (the controller's clock)
  double dt = 0.025;  // s, MPC step
  int horizon = 20;   // N
  SrbState x0;
  // Reference states at the end of steps k = 0..N-1 (i.e. at time + (k+1) dt).
  std::vector<SrbState> reference;
  // Stance flags for steps k = 0..N-1.
  gait::ContactTable contacts;
  // Foot positions (world) during step k: current feet for stance legs, planned
  // footholds for legs that touch down later in the horizon.
  std::vector<std::array<Vec3, kNumLegs>> feet_world;
  SrbParams params;
};

// The force constraints of one stance foot, shared by every MPC: G f >= h with
//   mu f_z +- f_x >= mu f_min, mu f_z +- f_y >= mu f_min, -f_z >= -f_max
// (SrbParams::min_normal_force; 0 gives the plain pyramid). f_z >= f_min follows from the pyramid
// rows (mu > 0), so it has no row of its own.
inline constexpr int kPyramidRows = 5;
Eigen::Matrix<double, kPyramidRows, 3> frictionPyramid(double mu);
Eigen::Matrix<double, kPyramidRows, 1> frictionPyramidBound(double f_max, double mu, double f_min);

// Sizes consistent with the horizon, finite numbers, rotations in SO(3), a positive
// mass, a symmetric positive-definite inertia, mu > 0 and f_max >= 0. Every MpcSolver
// answers an invalid problem with kInvalidProblem.
bool isValidProblem(const MpcProblem& problem);

enum class MpcStatus { kOk, kNotSolved, kQpFailed, kInvalidProblem };
const char* toString(MpcStatus status);

// A solution over the horizon: forces[k] is the 12-vector of world-frame foot
// forces (FR, FL, RR, RL; force of the ground on the foot) applied during step k.
struct MpcSolution {
  MpcStatus status = MpcStatus::kNotSolved;
  double time = 0.0;  // s, time of x0 of the problem it solves
  double dt = 0.0;
  std::vector<Vec12> forces_world;
  std::vector<SrbState> predicted;  // predicted states at the end of each step (may be empty)
  double solve_time_s = 0.0;        // wall-clock compute time of the last iterate()
  int qp_iterations = 0;

  bool valid() const { return status == MpcStatus::kOk && !forces_world.empty(); }
  // Force at controller time t: the step containing t (held past the horizon end).
  Vec12 forceAt(double t) const;
};

}  // namespace quietstep::mpc
