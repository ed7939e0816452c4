#pragma once
// Summary metrics of one run, as written to summary.json.
#include <string>

#include "quietstep/common/types.h"

namespace quietstep::sim {

struct RunSummary {
  std::string controller;
  bool fell = false;
  std::string failure_reason;       // "" when the run succeeded
  double failure_time_s = -1.0;     // s since the start of the walking phase, -1 when none
  double duration_s = 0.0;          // s of the walking (or standing) phase simulated
  double commanded_speed_mps = 0.0;
  double mean_forward_speed_mps = 0.0;   // body-frame forward speed, steady-state window
  double mean_lateral_speed_mps = 0.0;
  double mean_yaw_rate_radps = 0.0;
  double rms_roll_rate_radps = 0.0;
  double rms_pitch_rate_radps = 0.0;
  double max_abs_roll_rad = 0.0;
  double max_abs_pitch_rad = 0.0;
  double mean_height_m = 0.0;            // trunk origin above the ground
  double max_height_error_m = 0.0;       // |height - commanded| over the window
  double horizontal_drift_m = 0.0;       // distance between start and end (stand runs)
  double mpc_updates = 0.0;               // during the walking (or standing) phase
  double mpc_updates_per_s = 0.0;
  double mpc_solve_ms_median = 0.0;       // over every update of the run
  double mpc_solve_ms_p99 = 0.0;
  double mpc_failures = 0.0;              // failed solves (never used by the robot)
  double mpc_solve_time_mean_ms = 0.0;
  double mpc_solve_time_max_ms = 0.0;
  double wbc_time_mean_ms = 0.0;
  std::string estimator;                     // "kalman" or "ground-truth"
  double estimate_velocity_rms_error_mps = 0.0;  // body-frame velocity, estimate vs truth
  double estimate_height_rms_error_m = 0.0;
  double estimate_height_max_error_m = 0.0;
  double sensor_rejections = 0.0;            // samples the sensor check rejected (whole run)
  double wall_time_s = 0.0;

  std::string toJson() const;
};

}  // namespace quietstep::sim
