#pragma once
// External-force estimate on the trunk: a momentum observer (De Luca's generalized-momentum
// residual, applied to the robot's linear momentum).
//
// The robot's linear momentum changes by the foot forces, gravity and whatever else pushes on it
// (the handler's drag at the harness, a lean on a wall):  m dv/dt = sum f_feet + m g + f_ext.
// The residual r = K (m v - m v_0 - integral (sum f_feet + m g + r) dt) follows f_ext through a
// first-order lag of bandwidth K without differentiating the velocity. The foot forces are measured
// from the joint torques (model/robot_model.h footForceFromTorques). The MPC then plans with r as a
// known force (mpc/mpc_problem.h external_force_world), the WBIC's floating base as well.
#include "quietstep/common/settings.h"
#include "quietstep/common/types.h"

namespace quietstep::estimation {

// Off by default (the embedded defaults, which the convex MPCs use); the quiet and stair profiles
// switch it on for the footholds only (planning/foothold_planner.h external_force_gain), with
// plan_with_force false. Planning with it in the MPC and the WBIC lowered the NMPC's RMS roll rate
// under the 25 N drag at 1.2 m/s (swing 0.3 s) from 0.50 to 0.36 rad/s with feet counted on at their
// scheduled touchdown, but with the late-foot descent it doubled it, and on the mu 0.3 floor it cost
// 3 of 24 tuning runs (docs/experiments.md, unknown ground).
struct DisturbanceObserverSettings {
  bool enabled = false;
  bool plan_with_force = true;  // the MPC and the WBIC plan with the estimate (false: the footholds only)
  double bandwidth = 2.0;       // 1/s, K (a time constant of 0.5 s: the drag, not the steps)
  double max_force = 60.0;      // N, the estimate's magnitude is clamped here
};
void describe(SettingsVisitor& v, DisturbanceObserverSettings& s);

class DisturbanceObserver {
 public:
  DisturbanceObserver(double mass, DisturbanceObserverSettings settings = {});
  // Starts from rest with velocity `velocity_world` (m/s) and no force.
  void reset(const Vec3& velocity_world);
  // One step of dt seconds: the trunk's velocity now and the sum of the foot forces (world, N).
  void update(double dt, const Vec3& velocity_world, const Vec3& foot_force_sum_world, const Vec3& gravity_world);
  // One step in which the measurements are not trusted (a foot slides): the estimate stays, the
  // momentum balance absorbs the step so the estimate does not jump when updates resume.
  void hold(const Vec3& velocity_world);
  // N, world frame (zero when disabled or not yet reset).
  Vec3 force() const { return settings_.enabled ? force_ : Vec3::Zero(); }

 private:
  DisturbanceObserverSettings settings_;
  double mass_;
  bool started_ = false;
  Vec3 initial_momentum_ = Vec3::Zero();
  Vec3 integral_ = Vec3::Zero();
  Vec3 force_ = Vec3::Zero();
};

}  // namespace quietstep::estimation
