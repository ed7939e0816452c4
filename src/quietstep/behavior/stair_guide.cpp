#include "quietstep/behavior/stair_guide.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace quietstep::behavior {

std::string_view toString(StairPhase phase) {
  switch (phase) {
    case StairPhase::kWalking: return "walking";
    case StairPhase::kApproach: return "approach";
    case StairPhase::kStepOn: return "step_on";
    case StairPhase::kPauseAtStep: return "pause_at_step";
    case StairPhase::kClimb: return "climb";
    case StairPhase::kPauseAtTop: return "pause_at_top";
    case StairPhase::kDescend: return "descend";
  }
  return "unknown";
}

void validate(const StairGuideSettings& c) {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0 && std::isfinite(v))) throw std::invalid_argument(std::string("stairs.") + name + " must be > 0");
  };
  positive(c.approach_distance, "approach_distance");
  positive(c.approach_speed, "approach_speed");
  positive(c.step_on_distance, "step_on_distance");
  positive(c.climb_speed, "climb_speed");
  positive(c.descend_speed, "descend_speed");
  positive(c.min_rise, "min_rise");
  positive(c.min_drop, "min_drop");
  positive(c.top_stop_distance, "top_stop_distance");
  positive(c.level_tolerance, "level_tolerance");
  if (!(c.align_gain >= 0.0 && std::isfinite(c.align_gain)))
    throw std::invalid_argument("stairs.align_gain must be >= 0");
  positive(c.align_max_rate, "align_max_rate");
}

StairGuide::StairGuide(StairGuideSettings config) : config_(config) { validate(config_); }

namespace {

double meanOf(const std::array<double, kNumLegs>& h, Leg a, Leg b) { return 0.5 * (h[legIndex(a)] + h[legIndex(b)]); }

// The ground under all four feet on one level.
bool onOneLevel(const StairObservation& obs, double tolerance) {
  const auto [lo, hi] = std::minmax_element(obs.ground_height.begin(), obs.ground_height.end());
  return *hi - *lo < tolerance;
}

// Distance along a profile to its first known cell whose height satisfies `found`.
template <class Found>
std::optional<double> distanceToFirst(const std::vector<std::optional<double>>& profile, double spacing,
                                      Found found) {
  for (size_t i = 0; i < profile.size(); ++i)
    if (profile[i] && found(*profile[i])) return i * spacing;
  return std::nullopt;
}

}  // namespace

std::optional<double> StairGuide::distanceToRise(const StairObservation& obs, double front) const {
  return distanceToFirst(obs.profile, obs.profile_spacing, [&](double h) { return h > front + config_.min_rise; });
}

std::optional<double> StairGuide::distanceToDrop(const StairObservation& obs, double front) const {
  return distanceToFirst(obs.profile, obs.profile_spacing, [&](double h) { return h < front - config_.min_drop; });
}

// The edge ahead crosses the left line at dl and the right one at dr: its normal is at
// atan2(dr - dl, 2 offset) to the left of the heading. Turn toward it, but not for a difference of
// one map cell (2 cm over 0.5 m: 2.3 degrees); an edge more than 20 degrees off is not trusted (a side
// wall, a corner).
std::optional<double> StairGuide::alignRate(const StairObservation& obs) const {
  constexpr double kMaxAngle = 0.35;  // rad
  const std::array<double, kNumLegs>& h = obs.ground_height;
  const double front = meanOf(h, Leg::FR, Leg::FL);
  const double spacing = obs.profile_spacing_sides;
  const auto off_level = [&](double z) { return std::abs(z - front) > config_.min_drop; };
  const auto dl = distanceToFirst(obs.profile_left, spacing, off_level);
  const auto dr = distanceToFirst(obs.profile_right, spacing, off_level);
  if (!dl || !dr) return std::nullopt;
  const double angle = std::atan2(*dr - *dl, 2.0 * obs.profile_offset);
  if (std::abs(angle) > kMaxAngle) return std::nullopt;
  const bool one_cell = std::abs(*dr - *dl) <= spacing + 1e-9;  // the map's resolution, not an angle
  const double rate = one_cell ? 0.0 : config_.align_gain * angle;
  return std::clamp(rate, -config_.align_max_rate, config_.align_max_rate);
}

void StairGuide::advance(const StairObservation& obs) {
  const std::array<double, kNumLegs>& h = obs.ground_height;
  const double front = meanOf(h, Leg::FR, Leg::FL), rear = meanOf(h, Leg::RR, Leg::RL);
  const auto on_step = [&](Leg leg) { return h[legIndex(leg)] > floor_ + config_.min_rise; };
  switch (phase_) {
    case StairPhase::kWalking: {
      const std::optional<double> rise = distanceToRise(obs, front);
      if (rise && *rise < config_.approach_distance) {
        phase_ = StairPhase::kApproach;
        stood_at_step_ = false;
      }
      break;
    }
    case StairPhase::kApproach: {
      const std::optional<double> rise = distanceToRise(obs, front);
      if (on_step(Leg::FR) || on_step(Leg::FL)) {
        phase_ = StairPhase::kPauseAtStep;  // the map saw the step late: already on it
      } else if (rise && *rise < config_.step_on_distance) {
        phase_ = StairPhase::kStepOn;
      }
      break;
    }
    case StairPhase::kStepOn:
      if (obs.standing) stood_at_step_ = true;
      if (on_step(Leg::FR) || on_step(Leg::FL)) phase_ = StairPhase::kPauseAtStep;
      break;
    case StairPhase::kPauseAtStep:
      front_feet_up_ = on_step(Leg::FR) && on_step(Leg::FL);
      if (obs.standing && obs.go) phase_ = StairPhase::kClimb;
      break;
    case StairPhase::kClimb: {
      const bool on_top = onOneLevel(obs, config_.level_tolerance) && rear > floor_ + config_.min_rise;
      const std::optional<double> drop = distanceToDrop(obs, front);
      if (on_top && drop && *drop < config_.top_stop_distance) phase_ = StairPhase::kPauseAtTop;
      break;
    }
    case StairPhase::kPauseAtTop:
      if (obs.standing && obs.go) phase_ = StairPhase::kDescend;
      break;
    case StairPhase::kDescend:
      if (onOneLevel(obs, config_.level_tolerance) && rear < floor_ + config_.min_rise) phase_ = StairPhase::kWalking;
      break;
  }
}

// What each phase asks of the controller.
StairDecision StairGuide::decision() const {
  StairDecision d;
  if (phase_ != StairPhase::kWalking) d.yaw_rate = align_rate_.value_or(0.0);
  switch (phase_) {
    case StairPhase::kWalking: break;
    case StairPhase::kApproach: d.max_speed = config_.approach_speed; break;
    case StairPhase::kStepOn:
      if (!stood_at_step_) {  // slowing down from the trot first: planted at once it swayed over (E5)
        d.stop = true;
        break;
      }
      d.max_speed = config_.climb_speed;
      d.stair_gains = d.stair_gait = true;
      break;
    case StairPhase::kPauseAtStep:
      // Until the second front foot is up the robot walks on (with the stair gait after a step-on).
      d.stop = d.plant_now = front_feet_up_;
      d.max_speed = stood_at_step_ ? config_.climb_speed : config_.approach_speed;
      d.stair_gains = d.stair_gait = stood_at_step_;
      break;
    case StairPhase::kClimb:
      d.max_speed = config_.climb_speed;
      d.stair_gains = d.stair_gait = true;
      break;
    case StairPhase::kPauseAtTop:
      d.stop = true;
      d.stair_gains = true;
      break;
    case StairPhase::kDescend:
      d.max_speed = config_.descend_speed;
      d.stair_gains = d.stair_gait = true;
      break;
  }
  return d;
}

StairDecision StairGuide::update(const StairObservation& obs) {
  if (!floor_known_) latchFloor(obs);
  advance(obs);
  align_rate_ = alignRate(obs);
  // The floor is the level the robot walks on between stairs.
  if (phase_ == StairPhase::kWalking && onOneLevel(obs, config_.level_tolerance)) latchFloor(obs);
  return decision();
}

void StairGuide::latchFloor(const StairObservation& obs) {
  double sum = 0.0;
  for (double h : obs.ground_height) sum += h;
  floor_ = sum / kNumLegs;
  floor_known_ = true;
}

void describe(SettingsVisitor& v, StairGuideSettings& s) {
  v.field("approach_distance", s.approach_distance, {0.2, 3.0},
          "m from the front feet: slow down when a step is this close");
  v.field("approach_speed", s.approach_speed, {0.05, 1.0}, "m/s while approaching the first step");
  v.field("step_on_distance", s.step_on_distance, {0.05, 1.0}, "m from the front feet: stop, then step on");
  v.field("climb_speed", s.climb_speed, {0.05, 1.0}, "m/s on the stairs");
  v.field("descend_speed", s.descend_speed, {0.05, 1.0}, "m/s down the ramp");
  v.field("min_rise", s.min_rise, {0.01, 0.2}, "m above the floor that counts as a step");
  v.field("min_drop", s.min_drop, {0.01, 0.2}, "m below the landing that counts as a descent");
  v.field("top_stop_distance", s.top_stop_distance, {0.05, 2.0}, "m, stop on the landing when a descent is this close");
  v.field("level_tolerance", s.level_tolerance, {0.005, 0.1}, "m, four feet within this stand on one level");
  v.field("align_gain", s.align_gain, {0.0, 5.0}, "1/s, yaw rate per rad of angle to the edge ahead");
  v.field("align_max_rate", s.align_max_rate, {0.01, 1.0}, "rad/s");
}

}  // namespace quietstep::behavior
