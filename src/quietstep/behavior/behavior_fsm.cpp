#include "quietstep/behavior/behavior_fsm.h"

namespace quietstep::behavior {

std::string_view toString(Mode mode) {
  switch (mode) {
    case Mode::kPassive: return "passive";
    case Mode::kStandUp: return "stand_up";
    case Mode::kStand: return "stand";
    case Mode::kWalk: return "walk";
    case Mode::kDamping: return "damping";
  }
  return "unknown";
}

BehaviorFsm::BehaviorFsm(BehaviorSettings config) : config_(config) {}

void BehaviorFsm::enter(Mode mode, double t) {
  mode_ = mode;
  mode_start_ = t;
}

bool BehaviorFsm::update(double t, const BehaviorInputs& in) {
  const Mode before = mode_;
  if (in.fault && mode_ != Mode::kDamping && mode_ != Mode::kPassive) {
    enter(Mode::kDamping, t);
    return true;
  }
  switch (mode_) {
    case Mode::kPassive:
      if (in.start_requested && !in.fault) enter(Mode::kStandUp, t);
      break;
    case Mode::kStandUp:
      if (in.stand_up_done) enter(Mode::kStand, t);
      break;
    case Mode::kStand:
      if (in.walk_requested && !in.stop_requested && t - mode_start_ >= config_.min_stand_time) enter(Mode::kWalk, t);
      break;
    case Mode::kWalk:
      if (in.stop_requested && in.feet_settled) enter(Mode::kStand, t);
      break;
    case Mode::kDamping:
      break;
  }
  return mode_ != before;
}

void describe(SettingsVisitor& v, BehaviorSettings& s) {
  v.field("min_stand_time", s.min_stand_time, {0.0, 10.0}, "s standing before walking may start");
}

}  // namespace quietstep::behavior
