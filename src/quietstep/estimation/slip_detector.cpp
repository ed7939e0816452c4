#include "quietstep/estimation/slip_detector.h"

#include <algorithm>

namespace quietstep::estimation {

void describe(SettingsVisitor& v, SlipSettings& s) {
  v.field("speed_threshold", s.speed_threshold, {0.05, 2.0}, "m/s, horizontal speed of a loaded stance foot");
  v.field("relative_speed_threshold", s.relative_speed_threshold, {0.05, 2.0}, "m/s, between two stance feet");
  v.field("force_threshold", s.force_threshold, {1.0, 200.0}, "N of measured force: a loaded foot");
  v.field("min_stance_progress", s.min_stance_progress, {0.0, 1.0}, "share of the stance before a slip counts");
  v.field("max_stance_progress", s.max_stance_progress, {0.0, 1.0},
          "share of the stance after which it no longer counts");
  v.field("confirm_ticks", s.confirm_ticks, {1, 50}, "consecutive ticks above a threshold");
}

double tangentialRatio(const Vec3& force_world) {
  if (force_world.z() <= 0.0) return 0.0;
  return force_world.head<2>().norm() / force_world.z();
}

namespace {
constexpr int kGripTicks = 20;  // 40 ms at 500 Hz: a ratio held this long is not a torque spike
}  // namespace

SlipDetector::SlipDetector(SlipSettings settings) : settings_(settings) {}

bool SlipDetector::loaded(const FootObservation& feet, int leg) const {
  const double progress = feet.stance_progress[leg];
  return feet.stance[leg] && feet.measured_force[leg] >= settings_.force_threshold &&
         progress >= settings_.min_stance_progress && progress <= settings_.max_stance_progress;
}

// Fast over the estimated ground, or faster than another loaded stance foot by the relative threshold
// (the faster of the two is the one that slips).
bool SlipDetector::movingFast(const FootObservation& feet, int leg) const {
  const Eigen::Vector2d v = feet.velocity_world[leg].head<2>();
  if (v.norm() > settings_.speed_threshold) return true;
  for (int other = 0; other < kNumLegs; ++other) {
    if (other == leg || !loaded(feet, other)) continue;
    const Eigen::Vector2d w = feet.velocity_world[other].head<2>();
    if ((v - w).norm() > settings_.relative_speed_threshold && v.norm() >= w.norm()) return true;
  }
  return false;
}

std::array<std::optional<SlipOnset>, kNumLegs> SlipDetector::update(const FootObservation& feet) {
  std::array<std::optional<SlipOnset>, kNumLegs> onsets;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (!feet.stance[leg]) {
      fast_ticks_[leg] = 0;
      still_ticks_[leg] = 0;
      slipping_[leg] = false;
      continue;
    }
    const bool is_loaded = loaded(feet, leg);
    const bool fast = is_loaded && movingFast(feet, leg);
    const bool still = is_loaded && !fast && feet.velocity_world[leg].head<2>().norm() < 0.5 * settings_.speed_threshold;
    const double ratio = tangentialRatio(feet.measured_force_world[leg]);
    still_ticks_[leg] = still ? still_ticks_[leg] + 1 : 0;
    const int n = std::min(still_ticks_[leg], kGripTicks);
    held_ratio_mean_[leg] = n == 0 ? 0.0 : held_ratio_mean_[leg] + (ratio - held_ratio_mean_[leg]) / n;
    fast_ticks_[leg] = fast ? fast_ticks_[leg] + 1 : 0;
    measured_ratio_sum_[leg] = fast ? measured_ratio_sum_[leg] + ratio : 0.0;
    if (fast_ticks_[leg] >= settings_.confirm_ticks && !slipping_[leg]) {
      slipping_[leg] = true;
      onsets[leg] = SlipOnset{legFromIndex(leg), measured_ratio_sum_[leg] / fast_ticks_[leg]};
    }
    if (fast_ticks_[leg] == 0) slipping_[leg] = false;
  }
  return onsets;
}

double SlipDetector::heldRatio() const {
  double held = 0.0;
  for (int leg = 0; leg < kNumLegs; ++leg)
    if (still_ticks_[leg] >= kGripTicks) held = std::max(held, held_ratio_mean_[leg]);
  return held;
}

}  // namespace quietstep::estimation
