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
    case StairPhase::kPauseAtStep: return "pause_at_step";
    case StairPhase::kClimb: return "climb";
    case StairPhase::kPauseAtTop: return "pause_at_top";
    case StairPhase::kDescend: return "descend";
  }
  return "unknown";
}

void validate(const StairGuideConfig& c) {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0 && std::isfinite(v))) throw std::invalid_argument(std::string("stairs.") + name + " must be > 0");
  };
  positive(c.approach_distance, "approach_distance");
  positive(c.approach_speed, "approach_speed");
  positive(c.climb_speed, "climb_speed");
  positive(c.descend_speed, "descend_speed");
  positive(c.min_rise, "min_rise");
  positive(c.min_drop, "min_drop");
  positive(c.top_stop_distance, "top_stop_distance");
  positive(c.level_tolerance, "level_tolerance");
}

StairGuide::StairGuide(StairGuideConfig config) : config_(config) { validate(config_); }

namespace {

double meanOf(const std::array<double, kNumLegs>& h, Leg a, Leg b) { return 0.5 * (h[legIndex(a)] + h[legIndex(b)]); }

// The ground under all four feet (stance footholds and planned touchdowns) on one level.
bool onOneLevel(const StairObservation& obs, double tolerance) {
  const auto [lo, hi] = std::minmax_element(obs.ground_height.begin(), obs.ground_height.end());
  return *hi - *lo < tolerance;
}

}  // namespace

std::optional<double> StairGuide::distanceToRise(const StairObservation& obs, double front) const {
  for (size_t i = 0; i < obs.profile.size(); ++i)
    if (obs.profile[i] && *obs.profile[i] > front + config_.min_rise) return i * obs.profile_spacing;
  return std::nullopt;
}

std::optional<double> StairGuide::distanceToDrop(const StairObservation& obs, double front) const {
  for (size_t i = 0; i < obs.profile.size(); ++i)
    if (obs.profile[i] && *obs.profile[i] < front - config_.min_drop) return i * obs.profile_spacing;
  return std::nullopt;
}

void StairGuide::advance(const StairObservation& obs) {
  const std::array<double, kNumLegs>& h = obs.ground_height;
  const double front = meanOf(h, Leg::FR, Leg::FL), rear = meanOf(h, Leg::RR, Leg::RL);
  const auto on_step = [&](Leg leg) { return h[legIndex(leg)] > floor_ + config_.min_rise; };
  switch (phase_) {
    case StairPhase::kWalking: {
      const std::optional<double> rise = distanceToRise(obs, front);
      if (rise && *rise < config_.approach_distance) phase_ = StairPhase::kApproach;
      break;
    }
    case StairPhase::kApproach:
      // The first front foot up: stop; the other front foot finishes its steps onto the tread.
      if (on_step(Leg::FR) || on_step(Leg::FL)) phase_ = StairPhase::kPauseAtStep;
      break;
    case StairPhase::kPauseAtStep:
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
  switch (phase_) {
    case StairPhase::kWalking: break;
    case StairPhase::kApproach: d.max_speed = config_.approach_speed; break;
    case StairPhase::kPauseAtStep: d.stop = true; break;
    case StairPhase::kClimb:
      d.max_speed = config_.climb_speed;
      d.stair_gains = true;
      break;
    case StairPhase::kPauseAtTop:
      d.stop = true;
      d.stair_gains = true;
      break;
    case StairPhase::kDescend:
      d.max_speed = config_.descend_speed;
      d.stair_gains = true;
      break;
  }
  return d;
}

StairDecision StairGuide::update(const StairObservation& obs) {
  if (!floor_known_) latchFloor(obs);
  advance(obs);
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

}  // namespace quietstep::behavior
