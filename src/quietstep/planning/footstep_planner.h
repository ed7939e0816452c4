#pragma once
// Per-leg stance/swing bookkeeping over time: follows the gait schedule, latches
// the lift-off point, re-plans the touchdown every tick and evaluates the swing
// trajectory; predicts the feet over the MPC horizon (current feet for legs that
// stay in stance, planned footholds for legs that touch down later).
#include <array>
#include <optional>
#include <vector>

#include "quietstep/gait/gait_schedule.h"
#include "quietstep/planning/body_reference.h"
#include "quietstep/planning/foothold_planner.h"
#include "quietstep/planning/swing_trajectory.h"

namespace quietstep::planning {

struct LegTarget {
  bool stance = true;
  double stance_progress = 0.0;
  double swing_progress = 0.0;
  Vec3 position_world = Vec3::Zero();  // swing: trajectory; stance: where the foot is
  Vec3 velocity_world = Vec3::Zero();
  Vec3 acceleration_world = Vec3::Zero();
  Vec3 touchdown_world = Vec3::Zero();  // planned touchdown (swing) or stance foothold
};

// The ground under the footholds (control/map_terrain.h: the elevation map). Without one the
// ground is flat at BodyMotion::foot_center_height - foot_radius.
class FootholdTerrain {
 public:
  virtual ~FootholdTerrain() = default;
  // Where a foot aimed at the ground point `nominal` lands: x, y moved to steppable ground, z the
  // ground height there.
  virtual Vec3 landing(Leg leg, const Vec3& nominal) const = 0;
  // The highest ground on the way between two ground points (-inf if nothing is known).
  virtual double highestGroundBetween(const Vec3& from, const Vec3& to) const = 0;
  // The ground height at x, y (nullopt if unknown).
  virtual std::optional<double> heightAt(double x, double y) const = 0;
};

// What the foothold planner needs about the body, refreshed every tick.
struct BodyMotion {
  Vec3 position_world = Vec3::Zero();
  double yaw = 0.0;
  Vec3 velocity_world = Vec3::Zero();
  planning::VelocityCommand command;
  double com_height = 0.3;
  double foot_center_height = 0.02;  // ground + foot radius (flat ground)
  double pitch = 0.0;                // rad, of the body (caps the swing apex below the hips on terrain)
  Vec3 external_force_world = Vec3::Zero();  // N, the estimated steady external force on the trunk
  double weight = 0.0;                        // N, the robot's weight (0: footholds ignore the force)
};

// Early touchdown: a swing foot that meets the ground late in its swing becomes a
// stance foot at once (instead of being pushed into the ground until the scheduled
// touchdown, which kicks the body).
// Late touchdown: a foot that has not met the ground at its scheduled touchdown (the body
// pitched by a pull, ground lower than planned) stays a swing foot and keeps descending slowly
// below its touchdown, for at most late_max_time, instead of being counted on as a support that
// is not there (the MPC and the WBIC would plan its share of the weight onto air).
// Stumble: a swing foot that meets something before min_swing_progress (the side or the top of an
// object it did not know about) lifts and retries: its swing restarts from where it is, over the height
// it met plus stumble_lift, going up before it goes on, to the same touchdown on schedule.
struct ContactDetectionSettings {
  bool enabled = true;
  double force_threshold = 20.0;    // N of measured foot force
  double min_swing_progress = 0.5;  // only in the second half of the swing
  double late_descent_speed = 0.0;  // m/s below the touchdown; 0: a late foot enters stance on schedule
  double late_max_depth = 0.05;     // m below the planned touchdown
  double late_max_time = 0.08;      // s after the scheduled touchdown: then it is a stance foot anyway
  double stumble_lift = 0.0;        // m above the point of a stumble the retried swing clears; 0: off
  int stumble_max_retries = 2;      // per swing
};
void describe(SettingsVisitor& v, ContactDetectionSettings& s);

class FootstepPlanner {
 public:
  FootstepPlanner(gait::GaitSchedule gait, planning::SwingSettings swing, planning::FootholdPlanner footholds,
                  ContactDetectionSettings detection = {}, double foot_radius = 0.02);

  // Starts the gait clock at `t` with the feet where they are (all treated as in stance).
  void reset(double t, const std::array<Vec3, kNumLegs>& feet_world);
  // start_phase: where in its cycle the gait starts (a fraction of the period; 0 = its phase origin).
  void setGait(gait::GaitSchedule gait, double t, const std::array<Vec3, kNumLegs>& feet_world,
               double start_phase = 0.0);
  // Terrain-aware footholds (nullptr: flat ground). Not owned; must outlive the planner's use.
  void setTerrain(const FootholdTerrain* terrain) { terrain_ = terrain; }
  // Stopping without a stumble: from now on a foot in stance stays down and a swinging foot
  // finishes its swing and stays down -- back where it lifted off if it is in the first quarter of
  // its swing; halted() once every foot is down. setGait() clears it.
  void requestHalt();
  bool halting() const { return halting_; }
  bool halted() const;
  // Ground height under a leg's stance foot (in swing: under the foot it lifted). On terrain it is the
  // planned ground, or the map's height where the foot touched down if its sole is not at that height.
  double groundHeight(Leg leg) const { return ground_height_[legIndex(leg)]; }
  // Advances to time t with the measured feet, foot forces and the body motion.
  void update(double t, const std::array<Vec3, kNumLegs>& feet_world, const Vec4& foot_force, const BodyMotion& body);

  const LegTarget& target(Leg leg) const { return targets_[legIndex(leg)]; }
  gait::ContactFlags stance() const;
  const gait::GaitSchedule& gait() const { return gait_; }
  // True while a leg that touched down early waits for its scheduled stance.
  bool earlyContact(Leg leg) const { return early_contact_[legIndex(leg)]; }
  // True while a leg past its scheduled touchdown still looks for the ground.
  bool lateContact(Leg leg) const { return late_contact_[legIndex(leg)]; }
  double gaitTime(double t) const { return t - gait_start_; }

  // Contact table (stance at the middle of each step) and foot positions for steps
  // k = 0..N-1 of dt from time t.
  void predictHorizon(double t, int horizon, double dt, const BodyMotion& body, gait::ContactTable& contacts,
                      std::vector<std::array<Vec3, kNumLegs>>& feet) const;

 private:
  planning::FootholdInput footholdInput(const BodyMotion& body) const;
  // The foot-centre touchdown: the Raibert foothold on the terrain (the ground height in .z() of `ground`).
  Vec3 foothold(Leg leg, const planning::FootholdInput& in, double time_to_touchdown, double* ground = nullptr) const;
  void updateSwing(Leg leg, double t, double tg, const std::array<Vec3, kNumLegs>& feet_world,
                   const planning::FootholdInput& in, double body_pitch);
  void predictHalting(double tg, int horizon, double dt, gait::ContactTable& contacts,
                      std::vector<std::array<Vec3, kNumLegs>>& feet) const;
  void enterStance(Leg leg, double progress, const Vec3& foot_world);
  bool touchedDownEarly(Leg leg, double tg, double foot_force) const;
  double sinceScheduledTouchdown(Leg leg, double tg) const;
  bool stillLate(Leg leg, double tg, double foot_force) const;
  void reactToStumble(Leg leg, double t, double tg, const Vec3& foot_world, double foot_force);
  void retrySwing(Leg leg, double t, double tg, const Vec3& foot_world);
  void limitApex(Leg leg, const Vec3& touchdown, const planning::FootholdInput& in, double body_pitch);
  // On terrain the touchdown is frozen late in the swing (kFreezeSwingProgress).
  bool touchdownFrozen(double swing_progress) const;
  void descendLate(Leg leg, double tg);
  double groundUnder(const Vec3& foot_world, double planned) const;

  gait::GaitSchedule gait_;
  planning::SwingSettings swing_params_;
  planning::FootholdPlanner footholds_;
  ContactDetectionSettings detection_;
  double foot_radius_;
  std::array<bool, kNumLegs> early_contact_{};
  std::array<bool, kNumLegs> late_contact_{};
  double gait_start_ = 0.0;
  std::array<LegTarget, kNumLegs> targets_;
  std::array<std::optional<planning::SwingTrajectory>, kNumLegs> swings_;
  std::array<Vec3, kNumLegs> stance_foot_world_;
  std::array<double, kNumLegs> liftoff_time_{};
  std::array<double, kNumLegs> ground_height_{};
  std::array<double, kNumLegs> planned_ground_{};  // of the swing's touchdown
  std::array<Vec3, kNumLegs> liftoff_point_{};     // where the current swing lifted off
  std::array<int, kNumLegs> retries_{};            // stumbles of the current swing (reset at lift-off)
  std::array<bool, kNumLegs> stumble_armed_{};     // the force dropped since lift-off or the last stumble
  std::array<double, kNumLegs> stumble_clearance_{};  // foot-centre height a retried swing clears
  const FootholdTerrain* terrain_ = nullptr;
  bool halting_ = false;
  std::array<bool, kNumLegs> held_{};             // halting: this foot is down and stays down
  std::array<bool, kNumLegs> back_to_liftoff_{};  // halting: this swing lands where it lifted off
};

}  // namespace quietstep::planning
