#pragma once
// Accumulates the summary metrics over the walking (or standing) phase.
#include <vector>

#include "quietstep/sim/run_summary.h"
#include "quietstep/sim/tick_sample.h"

namespace quietstep::sim {

class RunMetrics {
 public:
  // steady_start: phase time after which speeds count (after the command ramp).
  RunMetrics(double steady_start, double commanded_height);
  void add(const TickSample& sample);
  // Fills the metric fields of `summary` (leaves controller/failure fields alone).
  void finish(RunSummary& summary) const;

 private:
  void addEstimateError(const RobotState& estimate, const RobotState& truth);
  double steady_start_, commanded_height_;
  long samples_ = 0, steady_samples_ = 0, mpc_updates_ = 0, wbc_samples_ = 0;
  double sum_roll_rate2_ = 0, sum_pitch_rate2_ = 0, max_roll_ = 0, max_pitch_ = 0;
  double sum_vx_ = 0, sum_vy_ = 0, sum_yaw_rate_ = 0, sum_height_ = 0, max_height_error_ = 0;
  double mpc_time_sum_ = 0, mpc_time_max_ = 0, wbc_time_sum_ = 0;
  Vec3 first_position_ = Vec3::Zero(), last_position_ = Vec3::Zero();
  double last_phase_time_ = 0.0;
  // Estimate against truth: body-frame velocity and height.
  double sum_velocity_error2_ = 0, sum_height_error2_ = 0, max_estimate_height_error_ = 0;
};

}  // namespace quietstep::sim
