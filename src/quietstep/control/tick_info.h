#pragma once
// What happened in one control tick (logs, metrics, tests) and what the controller reports about
// itself (ControllerStats: summaries, the operator).
#include <array>
#include <string>

#include "quietstep/behavior/behavior_fsm.h"
#include "quietstep/behavior/stair_guide.h"
#include "quietstep/gait/gait_schedule.h"
#include "quietstep/planning/body_reference.h"
#include "quietstep/safety/safety_monitor.h"
#include "quietstep/safety/sensor_check.h"

namespace quietstep::control {

struct TickInfo {
  double time = 0.0;
  behavior::Mode mode = behavior::Mode::kPassive;
  gait::ContactFlags planned_stance{};
  planning::VelocityCommand command;       // rate-limited command in force
  Vec12 mpc_forces_world = Vec12::Zero();  // MPC plan at this tick
  Vec12 wbc_forces_world = Vec12::Zero();  // after the WBIC relaxation
  Vec12 tau_ff = Vec12::Zero();
  std::array<Vec3, kNumLegs> foot_target_world{};
  std::array<Vec3, kNumLegs> foot_touchdown_world{};  // the planned touchdown (swing) or the foothold (stance)
  bool mpc_updated = false;
  double mpc_solve_time_s = 0.0;
  int mpc_qp_iterations = 0;
  double wbc_time_s = 0.0;
  bool wbc_ok = true;
  safety::SafetyFault fault = safety::SafetyFault::kNone;
  safety::SensorIssue sensor_issue = safety::SensorIssue::kNone;  // of this tick's sample
  behavior::StairPhase stair_phase = behavior::StairPhase::kWalking;
  std::array<double, kNumLegs> ground_height{};  // m, under each foot as the planner sees it
  double desired_pitch = 0.0;                    // rad, the body pitch reference (terrain)
  std::array<bool, kNumLegs> slipping{};         // a stance foot moving over the ground (slip_detector.h)
  double friction_coefficient = 0.0;             // the MPC's and the WBIC's, after the slips so far
  Vec3 external_force_world = Vec3::Zero();      // N, the disturbance observer's estimate acted on (0 after a slip)
};

struct ControllerStats {
  behavior::Mode mode = behavior::Mode::kPassive;
  safety::SafetyFault fault = safety::SafetyFault::kNone;  // the first trip (kNone: not tripped)
  std::string fault_detail;                                // its cause
  bool sensors_verified = false;                           // the start gate has seen safety.start_samples sane samples
  std::string start_detail;                                // why the start gate still waits ("" once verified)
  long sensor_rejections = 0;                              // samples the sensor check rejected, in all
  int consecutive_rejections = 0;                          // ... in a row, up to the last sample
  std::array<long, safety::kNumSensorIssues> sensor_issues{};  // per safety::SensorIssue
  int mpc_updates = 0, mpc_failures = 0;
  std::string mpc_thread_error;  // "" unless the real-time MPC thread got no priority or CPU

  bool tripped() const { return fault != safety::SafetyFault::kNone; }
  long count(safety::SensorIssue issue) const { return sensor_issues[static_cast<int>(issue)]; }
};

}  // namespace quietstep::control
