#include "quietstep/sim/run_metrics.h"

#include <algorithm>
#include <cmath>

#include "quietstep/common/so3.h"

namespace quietstep::sim {

RunMetrics::RunMetrics(double steady_start, double commanded_height)
    : steady_start_(steady_start), commanded_height_(commanded_height) {}

void RunMetrics::add(const TickSample& s) {
  if (s.phase_time < 0.0) return;
  const RobotState& st = s.truth->state;
  const Vec3 rpy = so3::rollPitchYaw(st.rotation());
  // Roll and pitch rates: body-frame angular velocity about x and y.
  if (samples_ == 0) first_position_ = st.position_world;
  last_position_ = st.position_world;
  last_phase_time_ = s.phase_time;
  ++samples_;
  sum_roll_rate2_ += st.omega_body.x() * st.omega_body.x();
  sum_pitch_rate2_ += st.omega_body.y() * st.omega_body.y();
  max_roll_ = std::max(max_roll_, std::abs(rpy.x()));
  max_pitch_ = std::max(max_pitch_, std::abs(rpy.y()));
  if (s.estimate != nullptr && s.truth_at_sample != nullptr) addEstimateError(*s.estimate, s.truth_at_sample->state);
  if (s.info->mpc_updated) {
    ++mpc_updates_;
    mpc_time_sum_ += s.info->mpc_solve_time_s;
    mpc_time_max_ = std::max(mpc_time_max_, s.info->mpc_solve_time_s);
  }
  if (s.info->wbc_time_s > 0.0) {
    ++wbc_samples_;
    wbc_time_sum_ += s.info->wbc_time_s;
  }
  if (s.phase_time < steady_start_) return;
  ++steady_samples_;
  const Vec3 v_body = st.velocityBody();
  sum_vx_ += v_body.x();
  sum_vy_ += v_body.y();
  sum_yaw_rate_ += st.omegaWorld().z();
  sum_height_ += st.position_world.z();
  max_height_error_ = std::max(max_height_error_, std::abs(st.position_world.z() - commanded_height_));
}

void RunMetrics::addEstimateError(const RobotState& estimate, const RobotState& truth) {
  // Body frame: what the controller acts on, and blind to the IMU's yaw drift.
  const Vec3 velocity_error = estimate.velocityBody() - truth.velocityBody();
  const double height_error = estimate.position_world.z() - truth.position_world.z();
  sum_velocity_error2_ += velocity_error.squaredNorm();
  sum_height_error2_ += height_error * height_error;
  max_estimate_height_error_ = std::max(max_estimate_height_error_, std::abs(height_error));
}

void RunMetrics::finish(RunSummary& r) const {
  const double n = std::max<long>(samples_, 1);
  const double ns = std::max<long>(steady_samples_, 1);
  r.duration_s = last_phase_time_;
  r.rms_roll_rate_radps = std::sqrt(sum_roll_rate2_ / n);
  r.rms_pitch_rate_radps = std::sqrt(sum_pitch_rate2_ / n);
  r.max_abs_roll_rad = max_roll_;
  r.max_abs_pitch_rad = max_pitch_;
  r.mean_forward_speed_mps = sum_vx_ / ns;
  r.mean_lateral_speed_mps = sum_vy_ / ns;
  r.mean_yaw_rate_radps = sum_yaw_rate_ / ns;
  r.mean_height_m = sum_height_ / ns;
  r.max_height_error_m = max_height_error_;
  r.horizontal_drift_m = (last_position_ - first_position_).head<2>().norm();
  r.mpc_updates = static_cast<double>(mpc_updates_);
  r.mpc_updates_per_s = last_phase_time_ > 0.0 ? mpc_updates_ / last_phase_time_ : 0.0;
  r.mpc_solve_time_mean_ms = mpc_updates_ > 0 ? 1e3 * mpc_time_sum_ / mpc_updates_ : 0.0;
  r.mpc_solve_time_max_ms = 1e3 * mpc_time_max_;
  r.wbc_time_mean_ms = wbc_samples_ > 0 ? 1e3 * wbc_time_sum_ / wbc_samples_ : 0.0;
  r.estimate_velocity_rms_error_mps = std::sqrt(sum_velocity_error2_ / n);
  r.estimate_height_rms_error_m = std::sqrt(sum_height_error2_ / n);
  r.estimate_height_max_error_m = max_estimate_height_error_;
}

}  // namespace quietstep::sim
