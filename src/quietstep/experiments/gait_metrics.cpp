#include "quietstep/experiments/gait_metrics.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <stdexcept>

namespace quietstep::experiments::metrics {

double decibels(double power_ratio) {
  return power_ratio > 0.0 ? 10.0 * std::log10(power_ratio) : -std::numeric_limits<double>::infinity();
}

// ---- Signals ----

void SignalStats::add(double x) {
  ++count_;
  sum_ += x;
  sum_sq_ += x * x;
  peak_abs_ = std::max(peak_abs_, std::abs(x));
}

double SignalStats::mean() const { return count_ > 0 ? sum_ / static_cast<double>(count_) : 0.0; }

double SignalStats::rms() const { return count_ > 0 ? std::sqrt(sum_sq_ / static_cast<double>(count_)) : 0.0; }

double SignalStats::stddev() const {
  if (count_ == 0) return 0.0;
  const double m = mean();
  // max(0, ·): the difference of two nearly equal sums can round below zero.
  return std::sqrt(std::max(0.0, sum_sq_ / static_cast<double>(count_) - m * m));
}

double SignalStats::oscillationAmplitude() const { return std::sqrt(2.0) * stddev(); }

HighPassFilter::HighPassFilter(double cutoff_hz, double dt_s) : dt_(dt_s) {
  if (!(cutoff_hz > 0.0 && dt_s > 0.0 && cutoff_hz * dt_s < 0.5))
    throw std::invalid_argument("high-pass: need cutoff > 0, dt > 0 and the cutoff below the Nyquist frequency");
  const double k = std::tan(M_PI * cutoff_hz * dt_s);
  b_ = 1.0 / (1.0 + k);
  c_ = (1.0 - k) / (1.0 + k);
}

double HighPassFilter::filter(double x) {
  y_ = x_prev_ ? b_ * (x - *x_prev_) + c_ * y_ : 0.0;
  x_prev_ = x;
  return y_;
}

double HighPassFilter::gainAt(double frequency_hz) const {
  const std::complex<double> z_inv = std::polar(1.0, -2.0 * M_PI * frequency_hz * dt_);
  return std::abs(b_ * (1.0 - z_inv) / (1.0 - c_ * z_inv));
}

HighPassPower::HighPassPower(int channels, double cutoff_hz, double dt_s)
    : filters_(channels, HighPassFilter(cutoff_hz, dt_s)), sum_sq_(channels, 0.0) {}

void HighPassPower::add(const Eigen::VectorXd& x) {
  if (x.size() != static_cast<Eigen::Index>(filters_.size()))
    throw std::invalid_argument("high-pass power: wrong number of channels");
  for (size_t j = 0; j < filters_.size(); ++j) {
    const double y = filters_[j].filter(x[static_cast<Eigen::Index>(j)]);
    sum_sq_[j] += y * y;
  }
  ++count_;
}

double HighPassPower::powerSum() const {
  if (count_ == 0) return 0.0;
  double total = 0.0;
  for (double s : sum_sq_) total += s / static_cast<double>(count_);
  return total;
}

MotorNoise::MotorNoise(const Vec12& rotor_inertia, double cutoff_hz, double dt_s)
    : rotor_inertia_(rotor_inertia),
      dt_(dt_s),
      winding_(kNumJoints, cutoff_hz, dt_s),
      gear_(kNumJoints, cutoff_hz, dt_s),
      damping_(kNumJoints, cutoff_hz, dt_s) {
  if (!(rotor_inertia.allFinite() && rotor_inertia.minCoeff() >= 0.0))
    throw std::invalid_argument("motor noise: the rotor inertias must be finite and >= 0");
}

void MotorNoise::add(const Vec12& motor_torque, const Vec12& joint_velocity, const Vec12& damping_torque) {
  winding_.add(motor_torque);
  damping_.add(damping_torque);
  // The rotor's inertial torque needs an acceleration: from the second sample on.
  if (last_velocity_) gear_.add(rotor_inertia_.cwiseProduct(joint_velocity - *last_velocity_) / dt_);
  last_velocity_ = joint_velocity;
}

std::optional<double> BackwardDifference::add(double t_s, double x) {
  std::optional<double> rate;
  if (t_prev_ && t_s > *t_prev_) rate = (x - *x_prev_) / (t_s - *t_prev_);
  t_prev_ = t_s;
  x_prev_ = x;
  return rate;
}

// ---- Touchdowns ----

double impactEnergy(const robot::TouchdownEvent& e, double tangential_weight) {
  const double vn = e.normal_speed_mps, vt = e.tangential_speed_mps;
  return 0.5 * e.effective_mass_kg * (vn * vn + tangential_weight * vt * vt);
}

ImpactNoise impactNoise(const std::vector<robot::TouchdownEvent>& events, double window_s,
                        const ImpactNoiseOptions& options) {
  ImpactNoise n;
  if (events.empty() || !(window_s > 0.0)) return n;
  double total_j = 0.0;
  for (const auto& e : events) {
    const double energy = impactEnergy(e, options.tangential_weight);
    total_j += energy;
    n.peak_energy_j = std::max(n.peak_energy_j, energy);
  }
  n.power_w = total_j / window_s;
  n.level_abs_db = decibels(n.power_w);
  n.level_db = decibels(n.power_w / options.reference_power_w);
  n.peak_abs_db = decibels(n.peak_energy_j);
  n.peak_db = decibels(n.peak_energy_j / options.reference_energy_j);
  return n;
}

SpeedSummary touchdownNormalSpeed(const std::vector<robot::TouchdownEvent>& events) {
  SpeedSummary s;
  if (events.empty()) return s;
  std::vector<double> speeds;
  for (const auto& e : events) speeds.push_back(e.normal_speed_mps);
  double sum = 0.0;
  for (double v : speeds) sum += v;
  s.mean_mps = sum / static_cast<double>(speeds.size());
  s.p95_mps = percentile(speeds, 0.95);
  return s;
}

StrideSummary strideSummary(const std::vector<robot::TouchdownEvent>& events) {
  std::map<int, std::vector<const robot::TouchdownEvent*>> by_leg;
  for (const auto& e : events) by_leg[e.leg].push_back(&e);
  StrideSummary s;
  double length_sum = 0.0, period_sum = 0.0;
  for (auto& [leg, list] : by_leg) {
    std::sort(list.begin(), list.end(), [](auto* a, auto* b) { return a->time_s < b->time_s; });
    const robot::TouchdownEvent* step = list.front();  // the first touch of the current step
    for (size_t k = 1; k < list.size(); ++k) {
      if (list[k]->time_s - step->time_s < kSameStepWindow) continue;  // a bounce
      length_sum += (list[k]->foot_position_world - step->foot_position_world).head<2>().norm();
      period_sum += list[k]->time_s - step->time_s;
      ++s.strides;
      step = list[k];
    }
  }
  if (s.strides == 0 || !(period_sum > 0.0)) return s;
  s.stride_length_m = length_sum / s.strides;
  s.step_frequency_hz = s.strides / period_sum;
  return s;
}

int sideTouchdowns(const std::vector<robot::TouchdownEvent>& events) {
  constexpr double kMaxSideNormalZ = 0.5;  // cos 60°
  return static_cast<int>(std::count_if(events.begin(), events.end(), [](const robot::TouchdownEvent& e) {
    return e.normal_world.z() < kMaxSideNormalZ;
  }));
}

double forceRateDb(const std::vector<robot::TouchdownEvent>& events) {
  if (events.empty()) return -std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (const auto& e : events) sum += e.mean_square_force_rate;
  return decibels(sum / static_cast<double>(events.size()));
}

double tiltAngle(const Mat3& rotation_world_body) {
  // The body z axis in the world; atan2 keeps small tilts accurate (acos of R(2,2) would not).
  const Vec3 z_body = rotation_world_body.col(2);
  return std::atan2(z_body.head<2>().norm(), z_body.z());
}


// ---- Moving average ----

void MovingAverageMax::add(double t, double x) {
  constexpr double kEps = 1e-9;
  if (first_ < 0.0) first_ = t;
  samples_.emplace_back(t, x);
  sum_ += x;
  // Keep the samples of (t - window, t].
  while (samples_.front().first <= t - window_ + kEps) {
    sum_ -= samples_.front().second;
    samples_.pop_front();
  }
  if (t - first_ + kEps >= window_) best_ = std::max(best_, sum_ / static_cast<double>(samples_.size()));
}

}  // namespace quietstep::experiments::metrics
