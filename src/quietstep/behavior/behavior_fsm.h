#pragma once
// The behaviour state machine:
//   passive -> stand_up -> stand <-> walk,   any -> damping (safety trip or e-stop).
// Damping is terminal: the robot lies down under joint damping until restarted.
#include <string_view>

#include "quietstep/common/settings.h"

namespace quietstep::behavior {

enum class Mode { kPassive, kStandUp, kStand, kWalk, kDamping };
std::string_view toString(Mode mode);

struct BehaviorInputs {
  bool start_requested = false;  // leave passive and stand up
  bool stand_up_done = false;    // the stand-up trajectory has finished
  bool walk_requested = false;   // operator wants to walk
  bool stop_requested = false;   // operator wants to stand still
  bool feet_settled = true;      // walking: every foot is down after a halt (walk -> stand waits for it)
  bool fault = false;            // the safety monitor tripped, or an e-stop
};

struct BehaviorSettings {
  double min_stand_time = 0.5;  // s in stand before walking may start (settle)
};
void describe(SettingsVisitor& v, BehaviorSettings& s);

class BehaviorFsm {
 public:
  explicit BehaviorFsm(BehaviorSettings config = {});
  // Evaluates the transitions at time t; returns true if the mode changed.
  bool update(double t, const BehaviorInputs& in);
  Mode mode() const { return mode_; }
  double modeStartTime() const { return mode_start_; }

 private:
  void enter(Mode mode, double t);
  BehaviorSettings config_;
  Mode mode_ = Mode::kPassive;
  double mode_start_ = 0.0;
};

}  // namespace quietstep::behavior
