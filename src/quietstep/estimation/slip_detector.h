#pragma once
// Slip detection: a stance foot that moves over the ground.
//
// A loaded stance foot should be still (up to its rolling, a few cm/s). The detector compares each
// loaded stance foot's horizontal velocity in the world (the robot model at the estimated state:
// body velocity + leg kinematics) and, independently of the body-velocity estimate, the velocity of
// each stance foot relative to the other stance feet (the Kalman filter fuses the stance feet, so a
// single sliding foot drags the estimate and shows partly in the other feet; their difference does
// not). A foot slips when either speed stays above its threshold for `confirm_ticks` ticks.
//
// Each slip onset reports the ratio of tangential to normal force of the sliding foot, measured from
// the joint torques (model/robot_model.h footForceFromTorques) over the ticks that confirmed the
// slip: a sliding contact sits on its friction cone, so this ratio is the ground's coefficient
// (friction_estimator.h).
#include <array>
#include <optional>

#include "quietstep/common/legs.h"
#include "quietstep/common/settings.h"
#include "quietstep/common/types.h"

namespace quietstep::estimation {

struct SlipSettings {
  double speed_threshold = 0.3;           // m/s, horizontal foot speed over the ground (estimated)
  double relative_speed_threshold = 0.4;  // m/s, between two stance feet
  double force_threshold = 25.0;          // N of measured foot force: only a loaded foot can slip
  double min_stance_progress = 0.15;      // touchdown and lift-off transients are not slips
  double max_stance_progress = 0.85;
  int confirm_ticks = 3;  // consecutive ticks above a threshold
};
void describe(SettingsVisitor& v, SlipSettings& s);

// One tick's view of the feet.
struct FootObservation {
  std::array<bool, kNumLegs> stance{};                // planned stance
  std::array<double, kNumLegs> stance_progress{};     // 0..1 through the stance
  std::array<double, kNumLegs> measured_force{};      // N, the foot sensor
  std::array<Vec3, kNumLegs> velocity_world{};        // m/s, foot centre at the estimated state
  std::array<Vec3, kNumLegs> measured_force_world{};  // N, the ground reaction force from the joint torques
};

struct SlipOnset {
  Leg leg = Leg::FR;
  double measured_ratio = 0.0;  // |f_tangential| / f_normal while sliding (the mean over the confirming ticks)
};

// |f_xy| / f_z of a ground reaction force on flat ground (0 for f_z <= 0).
double tangentialRatio(const Vec3& force_world);

class SlipDetector {
 public:
  explicit SlipDetector(SlipSettings settings = {});
  // Returns the onsets of this tick (a foot reports once per slip, until it stops slipping or lifts).
  std::array<std::optional<SlipOnset>, kNumLegs> update(const FootObservation& feet);
  const std::array<bool, kNumLegs>& slipping() const { return slipping_; }
  // The largest force ratio a loaded stance foot holds without sliding (its mean over the last
  // kGripTicks ticks, the foot still over all of them), 0 if none: the ground's coefficient is at
  // least this.
  double heldRatio() const;

 private:
  bool loaded(const FootObservation& feet, int leg) const;
  bool movingFast(const FootObservation& feet, int leg) const;

  SlipSettings settings_;
  std::array<int, kNumLegs> fast_ticks_{};
  std::array<double, kNumLegs> measured_ratio_sum_{};  // over the current run of fast ticks
  std::array<bool, kNumLegs> slipping_{};
  std::array<int, kNumLegs> still_ticks_{};          // loaded and still, consecutive
  std::array<double, kNumLegs> held_ratio_mean_{};  // running mean of the ratio over them
};

}  // namespace quietstep::estimation
