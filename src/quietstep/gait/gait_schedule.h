#pragma once
// Periodic gait schedules defined in seconds, independent of any MPC horizon.
//
// Each leg i has a cycle phase phi_i(t) = frac(t / period + offset_i). The leg is in
// stance for phi_i in [0, duty_factor) and in swing for phi_i in [duty_factor, 1).
// A duty factor of 1 is standing (never swings).
#include <array>
#include <string>
#include <vector>

#include "quietstep/common/legs.h"
#include "quietstep/common/settings.h"
#include "quietstep/common/types.h"

namespace quietstep::gait {

struct GaitParams {
  std::string name = "stand";
  double period = 1.0;             // s, > 0
  double duty_factor = 1.0;        // fraction of the period in stance, in (0, 1]
  Vec4 phase_offsets = Vec4::Zero();  // per leg (FR, FL, RR, RL), each in [0, 1)
};

using ContactFlags = std::array<bool, kNumLegs>;
// Row k: which legs are in stance during MPC step k.
using ContactTable = std::vector<ContactFlags>;

class GaitSchedule {
 public:
  // Throws std::invalid_argument naming the bad parameter.
  explicit GaitSchedule(GaitParams params);

  // Trot: diagonal pairs (FR+RL, FL+RR) half a period apart; period = 2 * swing_time
  // when stance_time == swing_time (no double support, as in Cheetah's trot).
  static GaitSchedule trot(double swing_time, double stance_time);
  // Four-beat walk (lateral sequence RL, FL, RR, FR): duty factor 0.75, period 4 * swing_time,
  // offsets (FR, FL, RR, RL) = (0, 0.5, 0.25, 0.75), so exactly one leg swings at a time.
  static GaitSchedule walk(double swing_time);
  static GaitSchedule stand();

  const GaitParams& params() const { return params_; }
  double period() const { return params_.period; }
  double stanceTime() const { return params_.duty_factor * params_.period; }
  double swingTime() const { return (1.0 - params_.duty_factor) * params_.period; }
  bool isStanding() const { return params_.duty_factor >= 1.0; }

  // Cycle phase in [0, 1) of a leg at time t (seconds since the gait started). Every query
  // taking t accepts any finite t (negative t continues the schedule periodically backwards)
  // and throws std::invalid_argument for a non-finite t.
  double cyclePhase(Leg leg, double t) const;
  bool inStance(Leg leg, double t) const;
  // Progress through the current stance (swing) in [0, 1); 0 when in the other phase.
  double stanceProgress(Leg leg, double t) const;
  double swingProgress(Leg leg, double t) const;
  // Time until the leg's next touchdown (0 if in stance) / next lift-off (inf if standing).
  double timeToTouchdown(Leg leg, double t) const;
  double timeToLiftoff(Leg leg, double t) const;

  ContactFlags contacts(double t) const;
  // Contact flags for steps k = 0..horizon-1, sampled at the middle of each step,
  // t + (k + 0.5) dt. Throws std::invalid_argument unless horizon >= 0 and dt > 0.
  ContactTable contactTable(double t, int horizon, double dt) const;

 private:
  GaitParams params_;
};

// A walking gait as a profile names it (gait:, terrain.stair_gait:).
struct GaitSettings {
  std::string type = "trot";  // trot | walk | stand
  double swing_time = 0.25;   // s
  double stance_time = 0.25;  // s (trot; the walk's stance is three swings)
};
void describe(SettingsVisitor& v, GaitSettings& s);
// The schedule the settings name: trot(swing, stance), walk(swing) or stand().
GaitSchedule makeGait(const GaitSettings& s);

}  // namespace quietstep::gait
