#include "quietstep/experiments/run_metrics.h"

#include <algorithm>
#include <cmath>

#include "quietstep/common/so3.h"

namespace quietstep::experiments {

namespace {
// High-pass cutoff of the motor-noise proxy: the low end of the audible band, above the gait and
// the body's motion (< 10 Hz); the control rate (500 Hz) resolves it up to 250 Hz
// (docs/references.md [motor-noise-proxy]).
constexpr double kMotorNoiseCutoffHz = 20.0;

// The damping term of the motor law, k_d (q̇_des - q̇), of the command sent this tick at the true
// joint velocities (the motors' own encoders).
Vec12 dampingTorque(const LowCommand& command, const Vec12& joint_velocity) {
  Vec12 tau = Vec12::Zero();
  for (int i = 0; i < kNumJoints; ++i) {
    JointCommand damping_only;  // no position or feed-forward term
    damping_only.qd_des = command.joints[static_cast<size_t>(i)].qd_des;
    damping_only.kd = command.joints[static_cast<size_t>(i)].kd;
    tau[i] = motorTorque(damping_only, 0.0, joint_velocity[i]);
  }
  return tau;
}
}  // namespace

RunMetrics::RunMetrics(double steady_start, double commanded_height, const Vec12& rotor_inertia)
    : steady_start_(steady_start), commanded_height_(commanded_height), rotor_inertia_(rotor_inertia) {}

void RunMetrics::add(const sim::TickSample& s) {
  // The trunk's vertical acceleration: the mean over the tick (backward difference of the
  // true world-frame velocity of the trunk origin), free of the IMU's noise and bias.
  const std::optional<double> vertical_accel =
      vertical_velocity_rate_.add(s.truth->time, s.truth->state.velocity_world.z());
  if (s.phase_time < 0.0) return;
  const RobotState& st = s.truth->state;
  const Vec3 rpy = so3::rollPitchYaw(st.rotation());
  if (samples_ == 0) first_position_ = st.position_world;
  last_position_ = st.position_world;
  last_phase_time_ = s.phase_time;
  ++samples_;
  if (vertical_accel) vertical_accel_.add(*vertical_accel);
  addSignals(s);
  max_roll_ = std::max(max_roll_, std::abs(rpy.x()));
  max_pitch_ = std::max(max_pitch_, std::abs(rpy.y()));
  roll_.add(rpy.x());
  pitch_.add(rpy.y());
  max_z_ = std::max(max_z_, st.position_world.z());
  const behavior::StairPhase phase = s.info->stair_phase;
  const bool pause = phase == behavior::StairPhase::kPauseAtStep || phase == behavior::StairPhase::kPauseAtTop;
  if (pause && phase != stair_phase_) ++stair_pauses_;
  stair_phase_ = phase;
  for (int l = 0; l < kNumLegs; ++l) {
    if (s.info->slipping[l] && !slipping_[l]) ++slips_;
    slipping_[l] = s.info->slipping[l];
  }
  if (s.info->friction_coefficient > 0.0) min_friction_ = std::min(min_friction_, s.info->friction_coefficient);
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
  addSteadySignals(s);
  const Vec3 v_body = st.velocityBody();
  sum_vx_ += v_body.x();
  sum_vy_ += v_body.y();
  sum_yaw_rate_ += st.omegaWorld().z();
  sum_height_ += st.position_world.z();
  max_height_error_ = std::max(max_height_error_, std::abs(st.position_world.z() - commanded_height_));
}

void RunMetrics::addSignals(const sim::TickSample& s) {
  const RobotState& st = s.truth->state;
  // Roll and pitch rates: body-frame angular velocity about x and y.
  roll_rate_.add(st.omega_body.x());
  pitch_rate_.add(st.omega_body.y());
  yaw_rate_held_.add(s.phase_time, st.omegaWorld().z());
  tilt_.add(metrics::tiltAngle(st.rotation()));
  // Motor noise of the motors' applied torque (tau_est: exact in the simulator) and the true joint
  // velocities, at the sample rate; the filters need the period, known from the second sample on.
  if (!motor_noise_ && last_sample_time_ >= 0.0 && s.time > last_sample_time_)
    motor_noise_.emplace(rotor_inertia_, kMotorNoiseCutoffHz, s.time - last_sample_time_);
  if (motor_noise_ && s.sensors != nullptr && s.command != nullptr)
    motor_noise_->add(s.sensors->tau_est, st.qd, dampingTorque(*s.command, st.qd));
  last_sample_time_ = s.time;
}

void RunMetrics::addSteadySignals(const sim::TickSample& s) {
  // Against the rate-limited command in force (a command profile may change it).
  const double vx = s.truth->state.velocityBody().x();
  forward_velocity_.add(vx);
  forward_velocity_error_.add(vx - s.info->command.vx);
}

void RunMetrics::addTouchdowns(const std::vector<robot::TouchdownEvent>& events, double phase_start_time) {
  for (const auto& e : events)
    if (e.time_s >= phase_start_time) touchdowns_.push_back(e);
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
  r.rms_roll_rate_radps = roll_rate_.rms();
  r.rms_pitch_rate_radps = pitch_rate_.rms();
  r.max_abs_roll_rad = max_roll_;
  r.final_x_m = last_position_.x();
  r.max_trunk_z_m = max_z_;
  r.rms_roll_rad = roll_.rms();
  r.rms_pitch_rad = pitch_.rms();
  r.stair_pauses = stair_pauses_;
  r.slips = slips_;
  r.min_friction_estimate = min_friction_ < 1e9 ? min_friction_ : 0.0;
  r.final_stair_phase = std::string(behavior::toString(stair_phase_));
  r.max_abs_pitch_rad = max_pitch_;
  r.mean_forward_speed_mps = sum_vx_ / ns;
  r.mean_lateral_speed_mps = sum_vy_ / ns;
  r.mean_yaw_rate_radps = sum_yaw_rate_ / ns;
  r.max_yaw_rate_held_1s_radps = yaw_rate_held_.max();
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
  finishGait(r);
}

void RunMetrics::finishGait(RunSummary& r) const {
  r.peak_roll_rate_radps = roll_rate_.peakAbs();
  r.peak_pitch_rate_radps = pitch_rate_.peakAbs();
  r.orientation_error_rms_rad = tilt_.rms();
  r.vertical_accel_rms_mps2 = vertical_accel_.rms();
  r.motor_noise_proxy_db = motor_noise_ ? motor_noise_->levelDb() : metrics::decibels(0.0);
  r.motor_winding_db = metrics::decibels(motor_noise_ ? motor_noise_->windingPower() : 0.0);
  r.motor_gear_db = metrics::decibels(motor_noise_ ? motor_noise_->gearPower() : 0.0);
  r.motor_damping_db = metrics::decibels(motor_noise_ ? motor_noise_->dampingPower() : 0.0);
  r.forward_velocity_rms_error_mps = forward_velocity_error_.rms();
  r.forward_velocity_oscillation_mps = forward_velocity_.oscillationAmplitude();
  // Touchdowns: over the walking phase, T its simulated length.
  const double window = last_phase_time_;
  r.touchdowns = static_cast<double>(touchdowns_.size());
  r.touchdown_rate_hz = window > 0.0 ? touchdowns_.size() / window : 0.0;
  r.side_touchdowns = metrics::sideTouchdowns(touchdowns_);
  const metrics::SpeedSummary speed = metrics::touchdownNormalSpeed(touchdowns_);
  r.touchdown_speed_mean_mps = speed.mean_mps;
  r.touchdown_speed_p95_mps = speed.p95_mps;
  const metrics::ImpactNoise noise = metrics::impactNoise(touchdowns_, window);
  r.impact_noise_proxy_db = noise.level_abs_db;
  r.impact_peak_db = noise.peak_abs_db;
  const metrics::StrideSummary stride = metrics::strideSummary(touchdowns_);
  r.stride_length_m = stride.stride_length_m;
  r.step_frequency_hz = stride.step_frequency_hz;
  r.force_rate_db = metrics::forceRateDb(touchdowns_);
  double mass_sum = 0.0, peak_force_sum = 0.0;
  for (const auto& e : touchdowns_) {
    mass_sum += e.effective_mass_kg;
    peak_force_sum += e.peak_normal_force_n;
  }
  const double count = std::max<double>(touchdowns_.size(), 1.0);
  r.touchdown_effective_mass_mean_kg = mass_sum / count;
  r.touchdown_peak_force_mean_n = peak_force_sum / count;
}

}  // namespace quietstep::experiments
