#include "quietstep/sim/run_summary.h"

#include <iomanip>
#include <sstream>

namespace quietstep::sim {

namespace {
std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}
}  // namespace

std::string RunSummary::toJson() const {
  std::ostringstream s;
  s << std::setprecision(6);
  s << "{\n"
    << "  \"controller\": \"" << escape(controller) << "\",\n"
    << "  \"fell\": " << (fell ? "true" : "false") << ",\n"
    << "  \"failure_reason\": \"" << escape(failure_reason) << "\",\n"
    << "  \"failure_time_s\": " << failure_time_s << ",\n"
    << "  \"duration_s\": " << duration_s << ",\n"
    << "  \"commanded_speed_mps\": " << commanded_speed_mps << ",\n"
    << "  \"mean_forward_speed_mps\": " << mean_forward_speed_mps << ",\n"
    << "  \"mean_lateral_speed_mps\": " << mean_lateral_speed_mps << ",\n"
    << "  \"mean_yaw_rate_radps\": " << mean_yaw_rate_radps << ",\n"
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
    << "  \"estimator\": \"" << escape(estimator) << "\",\n"
    << "  \"estimate_velocity_rms_error_mps\": " << estimate_velocity_rms_error_mps << ",\n"
    << "  \"estimate_height_rms_error_m\": " << estimate_height_rms_error_m << ",\n"
    << "  \"estimate_height_max_error_m\": " << estimate_height_max_error_m << ",\n"
    << "  \"sensor_rejections\": " << sensor_rejections << ",\n"
    << "  \"wall_time_s\": " << wall_time_s << "\n"
    << "}\n";
  return s.str();
}

}  // namespace quietstep::sim
