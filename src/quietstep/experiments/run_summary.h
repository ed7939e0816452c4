#pragma once
// Summary metrics of one run, as written to summary.json.
#include <string>

#include "quietstep/common/types.h"
#include "quietstep/sim/terrain.h"

namespace quietstep::experiments {

struct RunSummary {
  std::string scenario;  // scenario name ("" for a plain run)
  std::string controller;
  bool fell = false;
  std::string failure_reason;    // "" when the run succeeded
  double failure_time_s = -1.0;  // s since the start of the walking phase, -1 when none
  double duration_s = 0.0;       // s of the walking (or standing) phase simulated
  double commanded_speed_mps = 0.0;
  double mean_forward_speed_mps = 0.0;  // body-frame forward speed, steady-state window
  double mean_lateral_speed_mps = 0.0;
  double mean_yaw_rate_radps = 0.0;
  double max_yaw_rate_held_1s_radps = 0.0;  // the largest world-frame yaw rate averaged over 1 s (E3)
  double rms_roll_rate_radps = 0.0;
  double rms_pitch_rate_radps = 0.0;
  double max_abs_roll_rad = 0.0;
  double max_abs_pitch_rad = 0.0;
  double mean_height_m = 0.0;       // trunk origin above the ground
  double max_height_error_m = 0.0;  // |height - commanded| over the window
  double horizontal_drift_m = 0.0;  // distance between start and end (stand runs)
  double mpc_updates = 0.0;         // during the walking (or standing) phase
  double mpc_updates_per_s = 0.0;
  double mpc_solve_ms_median = 0.0;  // over every update of the run
  double mpc_solve_ms_p99 = 0.0;
  double mpc_failures = 0.0;  // failed solves (never used by the robot)
  double mpc_solve_time_mean_ms = 0.0;
  double mpc_solve_time_max_ms = 0.0;
  double wbc_time_mean_ms = 0.0;
  std::string estimator;                         // "kalman" or "ground-truth"
  double estimate_velocity_rms_error_mps = 0.0;  // body-frame velocity, estimate vs truth
  double estimate_height_rms_error_m = 0.0;
  double estimate_height_max_error_m = 0.0;
  double sensor_rejections = 0.0;  // samples the sensor check rejected (whole run)
  // Gait and impact metrics over the walking phase (gait_metrics.h). The dB values are -inf
  // (JSON null) when there was nothing to measure.
  double touchdowns = 0.0;                // foot touchdowns (>= 30 ms airborne before contact)
  double touchdown_rate_hz = 0.0;         // touchdowns per second
  double side_touchdowns = 0.0;           // of them, first contact on a side face (a stubbed toe)
  double touchdown_speed_mean_mps = 0.0;  // foot normal speed on the step before contact
  double touchdown_speed_p95_mps = 0.0;
  double touchdown_effective_mass_mean_kg = 0.0;  // 1 / (n' J M^-1 J' n) at the foot
  double touchdown_peak_force_mean_n = 0.0;       // peak normal force in the 20 ms after touchdown
  // Impact-noise proxy, a simulation proxy in dB(rel) (never dBA): 10 log10(sum E_i / T re 1 W),
  // E_i = m_eff v_n^2 / 2. Only differences against a baseline run mean anything.
  double impact_noise_proxy_db = 0.0;
  double impact_peak_db = 0.0;                    // 10 log10(max E_i re 1 J), a simulation proxy, dB(rel)
  double stride_length_m = 0.0;                   // horizontal distance between a foot's touchdowns
  double step_frequency_hz = 0.0;                 // each foot's stepping rate (the gait-cycle frequency)
  double forward_velocity_rms_error_mps = 0.0;    // body-frame vx - command in force, steady window
  double forward_velocity_oscillation_mps = 0.0;  // sqrt(2) x std of body-frame vx, steady window
  double peak_roll_rate_radps = 0.0;
  double peak_pitch_rate_radps = 0.0;
  double orientation_error_rms_rad = 0.0;  // trunk tilt from level (roll-pitch, yaw excluded)
  double force_rate_db = 0.0;              // 10 log10(mean (dF_n/dt)^2 over touchdown windows re 1 (N/s)^2)
  // Motor-and-gear noise proxy (gait_metrics.h MotorNoise), a simulation proxy in dB(rel), re 1 (N m)^2
  // over 20-250 Hz: 10 log10(winding + gear), and each term alone (damping: the k_d term's share).
  double motor_noise_proxy_db = 0.0;
  double motor_winding_db = 0.0;
  double motor_gear_db = 0.0;
  double motor_damping_db = 0.0;
  double vertical_accel_rms_mps2 = 0.0;    // trunk origin, world z, tick mean (truth)
  // Stairs (the guide-dog behaviour): where the robot ended, how high it got, its pauses.
  double final_x_m = 0.0;      // trunk origin, world x, at the end
  double max_trunk_z_m = 0.0;  // trunk origin, world z
  double rms_roll_rad = 0.0;   // walking phase
  double rms_pitch_rad = 0.0;
  double stair_pauses = 0.0;      // entries into pause_at_step or pause_at_top
  // Unknown ground (estimation/slip_detector.h, friction_estimator.h), walking phase.
  double slips = 0.0;                        // slip onsets of stance feet the controller detected
  double min_friction_estimate = 0.0;        // the lowest friction coefficient it used
  std::string final_stair_phase;  // behavior::StairPhase at the end
  // The stairs course (terrain type course) done as the guide-dog course asks: no fall, both pauses,
  // up to the landing and down past the foot of the ramp (courseCompleted). False on other terrain.
  bool course_completed = false;
  std::string commit;             // of the code that ran it (common/build_info.h)
  double wall_time_s = 0.0;

  std::string toJson() const;
  std::string gaitJson() const;  // the gait and impact keys of toJson()
};

// The stairs course of `terrain` completed by the run of `summary` (see RunSummary::course_completed).
bool courseCompleted(const RunSummary& summary, const sim::StairGeometry& terrain);

// The summary as `quietstep run` prints it; `out_dir` ("" = none) is where the files went.
std::string summaryText(const RunSummary& summary, const std::string& out_dir);

}  // namespace quietstep::experiments
