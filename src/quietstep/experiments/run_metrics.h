#pragma once
// Accumulates the summary metrics over the walking (or standing) phase: attitude, speed,
// gait and the impact-noise proxy (gait_metrics.h; a simulation proxy, dB(rel)).
#include <array>
#include <optional>
#include <vector>

#include "quietstep/experiments/gait_metrics.h"
#include "quietstep/experiments/run_summary.h"
#include "quietstep/robot/touchdown_monitor.h"
#include "quietstep/sim/tick_sample.h"

namespace quietstep::experiments {

class RunMetrics {
 public:
  // steady_start: phase time after which speeds count (after the command ramp); rotor_inertia: the
  // geared rotor inertia at each joint (kg m^2), for the motor-noise proxy's gear term.
  RunMetrics(double steady_start, double commanded_height, const Vec12& rotor_inertia = Vec12::Zero());
  void add(const sim::TickSample& sample);
  // The simulator's touchdowns (MujocoRobot::touchdowns()); those before `phase_start_time`
  // (s, simulation time: the start of the walking phase) are ignored. Call before finish().
  void addTouchdowns(const std::vector<robot::TouchdownEvent>& events, double phase_start_time);
  // Fills the metric fields of `summary` (leaves controller/failure fields alone).
  void finish(RunSummary& summary) const;

 private:
  void addEstimateError(const RobotState& estimate, const RobotState& truth);
  void addSignals(const sim::TickSample& s);
  void addSteadySignals(const sim::TickSample& s);
  void finishGait(RunSummary& r) const;
  double steady_start_, commanded_height_;
  long samples_ = 0, steady_samples_ = 0, mpc_updates_ = 0, wbc_samples_ = 0;
  double max_roll_ = 0, max_pitch_ = 0;
  metrics::SignalStats roll_, pitch_;
  double max_z_ = 0;
  int stair_pauses_ = 0;
  int slips_ = 0;
  std::array<bool, kNumLegs> slipping_{};
  double min_friction_ = 1e9;
  behavior::StairPhase stair_phase_ = behavior::StairPhase::kWalking;
  // Walking phase: body-frame roll and pitch rates, tilt from level, vertical acceleration.
  metrics::SignalStats roll_rate_, pitch_rate_, tilt_, vertical_accel_;
  metrics::MovingAverageMax yaw_rate_held_{1.0};  // world-frame yaw rate over any 1 s
  metrics::BackwardDifference vertical_velocity_rate_;  // of every sample, so the phase's first one has a rate
  Vec12 rotor_inertia_;
  std::optional<metrics::MotorNoise> motor_noise_;  // made once the sample period is known
  double last_sample_time_ = -1.0;
  // Steady window: forward speed and its error against the command in force.
  metrics::SignalStats forward_velocity_, forward_velocity_error_;
  std::vector<robot::TouchdownEvent> touchdowns_;  // of the walking phase
  double sum_vx_ = 0, sum_vy_ = 0, sum_yaw_rate_ = 0, sum_height_ = 0, max_height_error_ = 0;
  double mpc_time_sum_ = 0, mpc_time_max_ = 0, wbc_time_sum_ = 0;
  Vec3 first_position_ = Vec3::Zero(), last_position_ = Vec3::Zero();
  double last_phase_time_ = 0.0;
  // Estimate against truth: body-frame velocity and height.
  double sum_velocity_error2_ = 0, sum_height_error2_ = 0, max_estimate_height_error_ = 0;
};

}  // namespace quietstep::experiments
