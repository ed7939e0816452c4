#pragma once
// The guide-dog stair behaviour (the paper's "Stair climbing"; trained guide dogs do the same):
//
//   walking --(a step ahead within approach_distance)--> approach (slow)
//   approach --(the step within step_on_distance of the front feet)--> step_on: slow down, stand,
//       then walk on with the stair gait (three feet down), so the front feet step up one at a time
//   step_on --(a front foot lands on the first step)--> pause_at_step: walk on until the other front
//       foot is up too, then plant the feet at once; the handler feels the harness tilt with both
//       front feet up and the rear feet on the ground
//   pause_at_step --(the handler's "go")--> climb (slow, the stair gains)
//   climb --(all four feet on the top landing, a descent ahead within top_stop_distance)--> pause_at_top
//   pause_at_top --("go")--> descend (slow) --(all four feet back on level ground)--> walking
//
// Pure logic on what the controller observes (foot ground heights, the map's height profile ahead);
// it answers with a speed limit, whether to stop, whether the stair gains apply, and a yaw rate that
// squares the robot up to the next edge ahead (a riser or the top of the ramp), as a guide dog does:
// the heading estimate drifts, and a robot walking at an angle walks off the side of a 1.2 m ramp.
#include <optional>
#include <string_view>
#include <vector>

#include "quietstep/common/legs.h"
#include "quietstep/common/settings.h"

namespace quietstep::behavior {

enum class StairPhase { kWalking, kApproach, kStepOn, kPauseAtStep, kClimb, kPauseAtTop, kDescend };
std::string_view toString(StairPhase phase);

struct StairGuideSettings {
  double approach_distance = 1.0;   // m from the front feet: slow down when a step is this close
  double approach_speed = 0.35;     // m/s, while approaching the first step
  double step_on_distance = 0.45;   // m from the front feet: stop, then step on with the stair gait
  double climb_speed = 0.35;        // m/s on the stairs
  double descend_speed = 0.35;      // m/s down the ramp
  double min_rise = 0.05;           // m, ground this much above the floor counts as a step
  double min_drop = 0.03;           // m, ground this much below the landing counts as a descent
  double top_stop_distance = 0.45;  // m, stop on the landing when a descent starts this close ahead
  double level_tolerance = 0.03;    // m, four feet within this of each other stand on one level
  double align_gain = 0.5;          // 1/s, yaw rate per rad of angle to the edge ahead
  double align_max_rate = 0.15;     // rad/s
};
// Throws std::invalid_argument naming the first bad field.
void validate(const StairGuideSettings& config);
void describe(SettingsVisitor& v, StairGuideSettings& s);

// What the controller sees this tick.
struct StairObservation {
  std::array<double, kNumLegs> ground_height{};  // m, under each foot (in swing: where it lifted from)
  bool standing = false;  // the robot stands (every foot down after a stop)
  // Ground heights ahead of the front feet along the heading, every profile_spacing m (nullopt: unknown).
  std::vector<std::optional<double>> profile;
  double profile_spacing = 0.05;
  // Profiles on parallel lines profile_offset to the left and to the right, every profile_spacing_sides m
  // (for the angle of the edge ahead).
  std::vector<std::optional<double>> profile_left, profile_right;
  double profile_offset = 0.25;
  double profile_spacing_sides = 0.02;
  bool go = false;  // the handler said "go" since the last update
};

struct StairDecision {
  double max_speed = 1e9;     // m/s limit on the forward command
  bool stop = false;          // stand still (pause)
  bool plant_now = false;     // with stop: plant the feet now instead of after slowing down
  bool stair_gait = false;    // walk with the stair gait (chosen when a walk starts from a stand)
  std::optional<double> yaw_rate;  // rad/s replacing the commanded one (squaring up to the edge ahead)
  bool stair_gains = false;   // use the stair profile's joint gains
};

class StairGuide {
 public:
  explicit StairGuide(StairGuideSettings config = {});
  StairDecision update(const StairObservation& obs);
  StairPhase phase() const { return phase_; }
  // Ground level the robot walks on between stairs (the feet's mean ground while walking on one level).
  double floorHeight() const { return floor_; }

 private:
  void advance(const StairObservation& obs);  // the phase transitions
  StairDecision decision() const;             // what the current phase asks for
  void latchFloor(const StairObservation& obs);
  std::optional<double> distanceToRise(const StairObservation& obs, double front) const;
  std::optional<double> distanceToDrop(const StairObservation& obs, double front) const;
  std::optional<double> alignRate(const StairObservation& obs) const;
  StairGuideSettings config_;
  StairPhase phase_ = StairPhase::kWalking;
  double floor_ = 0.0;
  bool floor_known_ = false;
  bool front_feet_up_ = false;    // pause_at_step: both front feet on the first step
  bool stood_at_step_ = false;    // step_on: the robot has stopped before the step
  std::optional<double> align_rate_;  // from the last observation
};

}  // namespace quietstep::behavior
