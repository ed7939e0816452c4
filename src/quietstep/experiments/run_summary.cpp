#include "quietstep/experiments/run_summary.h"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "quietstep/common/json.h"
#include "quietstep/common/text_format.h"

namespace quietstep::experiments {

namespace {
// A level in dB of no energy is -inf: written as null.
std::string number(double value) { return jsonNumber(value, 6); }

std::string field(const char* key, double value) { return std::string("  \"") + key + "\": " + number(value) + ",\n"; }
}  // namespace

// The dB keys are a simulation proxy, dB(rel): compare them only against a baseline run.
std::string RunSummary::gaitJson() const {
  return field("touchdowns", touchdowns) + field("touchdown_rate_hz", touchdown_rate_hz) +
         field("side_touchdowns", side_touchdowns) +
         field("touchdown_speed_mean_mps", touchdown_speed_mean_mps) +
         field("touchdown_speed_p95_mps", touchdown_speed_p95_mps) +
         field("touchdown_effective_mass_mean_kg", touchdown_effective_mass_mean_kg) +
         field("touchdown_peak_force_mean_n", touchdown_peak_force_mean_n) +
         field("impact_noise_proxy_db", impact_noise_proxy_db) + field("impact_peak_db", impact_peak_db) +
         field("stride_length_m", stride_length_m) + field("step_frequency_hz", step_frequency_hz) +
         field("forward_velocity_rms_error_mps", forward_velocity_rms_error_mps) +
         field("forward_velocity_oscillation_mps", forward_velocity_oscillation_mps) +
         field("peak_roll_rate_radps", peak_roll_rate_radps) + field("peak_pitch_rate_radps", peak_pitch_rate_radps) +
         field("orientation_error_rms_rad", orientation_error_rms_rad) + field("force_rate_db", force_rate_db) +
         field("motor_noise_proxy_db", motor_noise_proxy_db) +
         field("motor_winding_db", motor_winding_db) + field("motor_gear_db", motor_gear_db) +
         field("motor_damping_db", motor_damping_db) + field("vertical_accel_rms_mps2", vertical_accel_rms_mps2);
}

std::string RunSummary::toJson() const {
  std::ostringstream s;
  s << std::setprecision(6);
  s << "{\n"
    << "  \"scenario\": " << jsonString(scenario) << ",\n"
    << "  \"controller\": " << jsonString(controller) << ",\n"
    << "  \"fell\": " << (fell ? "true" : "false") << ",\n"
    << "  \"failure_reason\": " << jsonString(failure_reason) << ",\n"
    << "  \"failure_time_s\": " << failure_time_s << ",\n"
    << "  \"duration_s\": " << duration_s << ",\n"
    << "  \"commanded_speed_mps\": " << commanded_speed_mps << ",\n"
    << "  \"mean_forward_speed_mps\": " << mean_forward_speed_mps << ",\n"
    << "  \"mean_lateral_speed_mps\": " << mean_lateral_speed_mps << ",\n"
    << "  \"mean_yaw_rate_radps\": " << mean_yaw_rate_radps << ",\n"
    << "  \"max_yaw_rate_held_1s_radps\": " << max_yaw_rate_held_1s_radps << ",\n"
    << "  \"rms_roll_rate_radps\": " << rms_roll_rate_radps << ",\n"
    << "  \"rms_pitch_rate_radps\": " << rms_pitch_rate_radps << ",\n"
    << "  \"max_abs_roll_rad\": " << max_abs_roll_rad << ",\n"
    << "  \"max_abs_pitch_rad\": " << max_abs_pitch_rad << ",\n"
    << "  \"mean_height_m\": " << mean_height_m << ",\n"
    << "  \"max_height_error_m\": " << max_height_error_m << ",\n"
    << "  \"horizontal_drift_m\": " << horizontal_drift_m << ",\n"
    << "  \"mpc_updates\": " << mpc_updates << ",\n"
    << "  \"mpc_updates_per_s\": " << mpc_updates_per_s << ",\n"
    << "  \"mpc_solve_ms_median\": " << mpc_solve_ms_median << ",\n"
    << "  \"mpc_solve_ms_p99\": " << mpc_solve_ms_p99 << ",\n"
    << "  \"mpc_failures\": " << mpc_failures << ",\n"
    << "  \"mpc_solve_time_mean_ms\": " << mpc_solve_time_mean_ms << ",\n"
    << "  \"mpc_solve_time_max_ms\": " << mpc_solve_time_max_ms << ",\n"
    << "  \"wbc_time_mean_ms\": " << wbc_time_mean_ms << ",\n"
    << "  \"estimator\": " << jsonString(estimator) << ",\n"
    << "  \"estimate_velocity_rms_error_mps\": " << estimate_velocity_rms_error_mps << ",\n"
    << "  \"estimate_height_rms_error_m\": " << estimate_height_rms_error_m << ",\n"
    << "  \"estimate_height_max_error_m\": " << estimate_height_max_error_m << ",\n"
    << "  \"sensor_rejections\": " << sensor_rejections << ",\n"
    << gaitJson() << "  \"final_x_m\": " << final_x_m << ",\n"
    << "  \"max_trunk_z_m\": " << max_trunk_z_m << ",\n"
    << "  \"rms_roll_rad\": " << rms_roll_rad << ",\n"
    << "  \"rms_pitch_rad\": " << rms_pitch_rad << ",\n"
    << "  \"stair_pauses\": " << stair_pauses << ",\n"
    << "  \"slips\": " << slips << ",\n"
    << "  \"min_friction_estimate\": " << min_friction_estimate << ",\n"
    << "  \"final_stair_phase\": " << jsonString(final_stair_phase) << ",\n"
    << "  \"course_completed\": " << (course_completed ? "true" : "false") << ",\n"
    << "  \"commit\": " << jsonString(commit) << ",\n"
    << "  \"wall_time_s\": " << wall_time_s << "\n"
    << "}\n";
  return s.str();
}

bool courseCompleted(const RunSummary& s, const sim::StairGeometry& g) {
  constexpr double kAboveLanding = 0.25;  // m, trunk origin above the top step: standing on the landing
  constexpr double kPastRampFoot = -0.3;  // m along x: the trunk origin is this far from the ramp's foot
  const double top = g.steps * g.rise;
  const double ramp_foot = g.start + (g.steps - 1) * g.tread + g.landing + top / std::tan(g.ramp_slope);
  return !s.fell && s.stair_pauses == 2.0 && s.max_trunk_z_m > top + kAboveLanding &&
         s.final_x_m > ramp_foot + kPastRampFoot;
}

std::string summaryText(const RunSummary& s, const std::string& out_dir) {
  std::string t = strprintf("quietstep run: controller %s, %.1f s %s\n", s.controller.c_str(), s.duration_s,
                            s.commanded_speed_mps != 0.0 ? "walking" : "in place");
  t += strprintf("  result            %s\n", s.fell ? ("FELL: " + s.failure_reason).c_str() : "did not fall");
  t += strprintf("  forward speed     %.3f m/s (commanded %.2f)\n", s.mean_forward_speed_mps, s.commanded_speed_mps);
  t += strprintf("  roll / pitch rate %.3f / %.3f rad/s RMS\n", s.rms_roll_rate_radps, s.rms_pitch_rate_radps);
  t += strprintf("  max |roll|/|pitch| %.3f / %.3f rad\n", s.max_abs_roll_rad, s.max_abs_pitch_rad);
  t += strprintf("  mean height       %.3f m\n", s.mean_height_m);
  t += strprintf("  MPC               %.0f updates (%.0f /s), solve %.2f ms median, %.2f ms p99, %.0f failed\n",
                 s.mpc_updates, s.mpc_updates_per_s, s.mpc_solve_ms_median, s.mpc_solve_ms_p99, s.mpc_failures);
  t += strprintf("  WBIC              %.3f ms mean per tick\n", s.wbc_time_mean_ms);
  t += strprintf(
      "  estimator         %s: velocity error %.3f m/s RMS, height error %.1f mm RMS; %.0f samples rejected\n",
      s.estimator.c_str(), s.estimate_velocity_rms_error_mps, 1e3 * s.estimate_height_rms_error_m, s.sensor_rejections);
  t += strprintf("  wall time         %.1f s\n", s.wall_time_s);
  if (!out_dir.empty())
    t += strprintf("  written           %s/log.csv, %s/touchdowns.csv, %s/summary.json\n", out_dir.c_str(),
                   out_dir.c_str(), out_dir.c_str());
  return t;
}

}  // namespace quietstep::experiments
