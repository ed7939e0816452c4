#include "quietstep/planning/footstep_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace quietstep::planning {

namespace {
// On terrain the touchdown is frozen for the last part of the swing: a landing re-chosen
// among map cells at the last moment would make the foot jump sideways just before contact.
constexpr double kFreezeSwingProgress = 0.6;
// A swing foot stays this far below its hip (the Go1's leg folded; thigh + calf are 0.43 m), and at
// least this far above the highest ground on its way.
constexpr double kMinHipToFoot = 0.18;
constexpr double kMinClearance = 0.03;
// On terrain a landing on another level is taken only early in the swing: the apex is set while the
// foot lifts, and a late switch onto a step sends the foot into the riser (without the lock, E5 course
// seeds 108 and 118 stub a toe: tests/closed_loop/test_stairs.cpp, claim e5-course-no-stubbed-toe).
constexpr double kLevelLockProgress = 0.3;
constexpr double kSameLevel = 0.03;  // m, the elevation map's edge height
// A halt puts a foot early in its swing back where it lifted off: at the pause on the first step a
// front foot that had just lifted off the tread would otherwise land on its next foothold, below it.
// Only early: a foot reversing late in its swing while the body moves on leaves it without support.
constexpr double kHaltReturnProgress = 0.25;
// A stumble retry needs this long before the scheduled touchdown: a shorter one would end after it, and
// the schedule's stance would make the target jump anyway.
constexpr double kMinRetryTime = 0.05;  // s
}  // namespace

FootstepPlanner::FootstepPlanner(gait::GaitSchedule gait, planning::SwingSettings swing,
                                 planning::FootholdPlanner footholds, ContactDetectionSettings detection,
                                 double foot_radius)
    : gait_(std::move(gait)),
      swing_params_(swing),
      footholds_(std::move(footholds)),
      detection_(detection),
      foot_radius_(foot_radius) {}

void FootstepPlanner::reset(double t, const std::array<Vec3, kNumLegs>& feet_world) {
  gait_start_ = t;
  for (Leg leg : kAllLegs) {
    const int l = legIndex(leg);
    targets_[l] = LegTarget{};
    targets_[l].position_world = targets_[l].touchdown_world = feet_world[l];
    stance_foot_world_[l] = feet_world[l];
    swings_[l].reset();
    early_contact_[l] = false;
    late_contact_[l] = false;
    held_[l] = false;
    back_to_liftoff_[l] = false;
    ground_height_[l] = planned_ground_[l] = feet_world[l].z() - foot_radius_;
  }
  halting_ = false;
}

void FootstepPlanner::requestHalt() {
  halting_ = true;
  for (int l = 0; l < kNumLegs; ++l)
    back_to_liftoff_[l] =
        !targets_[l].stance && swings_[l].has_value() && targets_[l].swing_progress < kHaltReturnProgress;
}

bool FootstepPlanner::halted() const {
  return halting_ && std::all_of(held_.begin(), held_.end(), [](bool held) { return held; });
}

Vec3 FootstepPlanner::foothold(Leg leg, const planning::FootholdInput& in, double time_to_touchdown,
                               double* ground) const {
  const Vec3 flat = footholds_.plan(leg, in, time_to_touchdown);  // z: the flat ground's foot centre
  const Vec3 landing = terrain_ ? terrain_->landing(leg, flat - Vec3(0.0, 0.0, foot_radius_))
                                : Vec3(flat - Vec3(0.0, 0.0, foot_radius_));
  if (ground) *ground = landing.z();
  return landing + Vec3(0.0, 0.0, foot_radius_);
}

void FootstepPlanner::setGait(gait::GaitSchedule gait, double t, const std::array<Vec3, kNumLegs>& feet_world,
                              double start_phase) {
  gait_ = std::move(gait);
  reset(t, feet_world);
  gait_start_ = t - start_phase * gait_.period();
}

planning::FootholdInput FootstepPlanner::footholdInput(const BodyMotion& body) const {
  planning::FootholdInput in;
  in.position_world = body.position_world;
  in.yaw = body.yaw;
  in.velocity_world = body.velocity_world;
  in.velocity_cmd_body = Vec3(body.command.vx, body.command.vy, 0.0);
  in.yaw_rate_cmd = body.command.yaw_rate;
  in.com_height = body.com_height;
  in.ground_height = body.foot_center_height;
  in.stance_time = gait_.stanceTime();
  in.external_force_world = body.external_force_world;
  in.weight = body.weight;
  return in;
}

void FootstepPlanner::enterStance(Leg leg, double progress, const Vec3& foot_world) {
  const int l = legIndex(leg);
  LegTarget& target = targets_[l];
  if (!target.stance) {  // touchdown: latch the foothold and the ground under it
    stance_foot_world_[l] = foot_world;
    ground_height_[l] = groundUnder(foot_world, planned_ground_[l]);
  }
  swings_[l].reset();
  back_to_liftoff_[l] = false;
  target.stance = true;
  target.stance_progress = progress;
  target.swing_progress = 0.0;
  target.position_world = target.touchdown_world = stance_foot_world_[l];
  target.velocity_world.setZero();
  target.acceleration_world.setZero();
}

bool FootstepPlanner::touchedDownEarly(Leg leg, double tg, double foot_force) const {
  return detection_.enabled && swings_[legIndex(leg)].has_value() &&
         gait_.swingProgress(leg, tg) >= detection_.min_swing_progress && foot_force >= detection_.force_threshold;
}

// s since the scheduled touchdown of a leg the schedule has in stance.
double FootstepPlanner::sinceScheduledTouchdown(Leg leg, double tg) const {
  return gait_.stanceProgress(leg, tg) * gait_.stanceTime();
}

// A swinging foot at or past its scheduled touchdown that still feels no ground (never while halting:
// a halt keeps the feet where they are).
bool FootstepPlanner::stillLate(Leg leg, double tg, double foot_force) const {
  const int l = legIndex(leg);
  if (!detection_.enabled || detection_.late_descent_speed <= 0.0 || halting_ || targets_[l].stance ||
      !swings_[l].has_value() || foot_force >= detection_.force_threshold)
    return false;
  return sinceScheduledTouchdown(leg, tg) < detection_.late_max_time;
}

// Straight down from the touchdown at late_descent_speed, to late_max_depth below it.
void FootstepPlanner::descendLate(Leg leg, double tg) {
  const int l = legIndex(leg);
  LegTarget& target = targets_[l];
  const double depth =
      std::min(detection_.late_descent_speed * sinceScheduledTouchdown(leg, tg), detection_.late_max_depth);
  target.swing_progress = 1.0;
  target.position_world = target.touchdown_world - Vec3(0.0, 0.0, depth);
  target.velocity_world =
      depth < detection_.late_max_depth ? Vec3(0.0, 0.0, -detection_.late_descent_speed) : Vec3::Zero();
  target.acceleration_world.setZero();
}

// A stumble: a swinging foot that feels a contact's force before min_swing_progress (later a contact is
// a touchdown) and before its touchdown is frozen on terrain, with time left for a retry and retries
// left, never while halting (a halt keeps the feet where they are). A foot pressed against an object
// keeps feeling it while it rises, so the reflex re-arms only once the force has dropped (also after
// lift-off): one contact is one stumble, not one per tick.
void FootstepPlanner::reactToStumble(Leg leg, double t, double tg, const Vec3& foot_world, double foot_force) {
  const int l = legIndex(leg);
  if (foot_force < detection_.force_threshold) {
    stumble_armed_[l] = true;
    return;
  }
  const double progress = gait_.swingProgress(leg, tg);
  const bool early = progress < detection_.min_swing_progress && !touchdownFrozen(progress);
  if (detection_.enabled && detection_.stumble_lift > 0.0 && !halting_ && swings_[l].has_value() &&
      stumble_armed_[l] && retries_[l] < detection_.stumble_max_retries && early &&
      gait_.timeToTouchdown(leg, tg) >= kMinRetryTime)
    retrySwing(leg, t, tg, foot_world);
}

// Lift and retry: the swing restarts where the foot is (the target jumps from the blocked trajectory to
// the foot, at rest: the foot is not where the old swing wanted it), for the time left to its scheduled
// touchdown; its apex clears the stumble point by stumble_lift (SwingTrajectory adds its apex height
// above that, within the hip's ceiling), and on a lift of more than 2 cm x and y wait for the first half
// of the rise, so the foot goes up before it goes on.
void FootstepPlanner::retrySwing(Leg leg, double t, double tg, const Vec3& foot_world) {
  const int l = legIndex(leg);
  SwingSettings retry = swing_params_;
  retry.step_up_delay = std::max(retry.step_up_delay, 0.5 * retry.lift_fraction);
  const Vec3 touchdown = swings_[l]->touchdown();
  swings_[l].emplace(foot_world, touchdown, gait_.timeToTouchdown(leg, tg), retry);
  stumble_clearance_[l] = foot_world.z() + detection_.stumble_lift;  // applied by limitApex, this tick on
  liftoff_time_[l] = t;
  stumble_armed_[l] = false;
  ++retries_[l];
}

// A foot that met a riser or slid off a nosing is not on the ground it was aimed at: when its sole is
// more than a level's height (3 cm) off the planned ground, the map's height where it is says where it
// stands. Otherwise the plan stands: near an edge the map's cells mix the two levels (E5 variants).
double FootstepPlanner::groundUnder(const Vec3& foot_world, double planned) const {
  if (terrain_ == nullptr || std::abs(foot_world.z() - foot_radius_ - planned) <= kSameLevel) return planned;
  const std::optional<double> z = terrain_->heightAt(foot_world.x(), foot_world.y());
  return z ? *z : planned;
}

void FootstepPlanner::update(double t, const std::array<Vec3, kNumLegs>& feet_world, const Vec4& foot_force,
                             const BodyMotion& body) {
  const double tg = gaitTime(t);
  const planning::FootholdInput in = footholdInput(body);
  for (Leg leg : kAllLegs) {
    const int l = legIndex(leg);
    if (held_[l]) {  // halted: mid-stance for the estimator's contact trust
      enterStance(leg, 0.5, feet_world[l]);
      continue;
    }
    if (gait_.inStance(leg, tg)) {
      early_contact_[l] = false;
      late_contact_[l] = stillLate(leg, tg, foot_force[l]);
      if (late_contact_[l]) {
        descendLate(leg, tg);
        continue;
      }
      enterStance(leg, gait_.stanceProgress(leg, tg), feet_world[l]);
      held_[l] = halting_;
      continue;
    }
    if (early_contact_[l] || touchedDownEarly(leg, tg, foot_force[l])) {
      early_contact_[l] = true;
      enterStance(leg, 0.0, feet_world[l]);
      held_[l] = halting_;
      continue;
    }
    reactToStumble(leg, t, tg, feet_world[l], foot_force[l]);
    updateSwing(leg, t, tg, feet_world, in, body.pitch);
  }
}

void FootstepPlanner::updateSwing(Leg leg, double t, double tg, const std::array<Vec3, kNumLegs>& feet_world,
                                  const planning::FootholdInput& in, double body_pitch) {
  const int l = legIndex(leg);
  LegTarget& target = targets_[l];
  const double progress = gait_.swingProgress(leg, tg);
  const bool frozen = swings_[l].has_value() && touchdownFrozen(progress);
  double ground = planned_ground_[l];
  Vec3 touchdown = frozen ? swings_[l]->touchdown() : foothold(leg, in, gait_.timeToTouchdown(leg, tg), &ground);
  const bool other_level = std::abs(ground - planned_ground_[l]) > kSameLevel;
  if (back_to_liftoff_[l]) {
    touchdown = liftoff_point_[l];  // where the swing began (a retried swing starts at the stumble)
    ground = ground_height_[l];  // still the ground it lifted from
  } else if (!frozen && terrain_ != nullptr && swings_[l].has_value() && progress >= kLevelLockProgress &&
             other_level) {
    touchdown = swings_[l]->touchdown();  // too late to reach another level
    ground = planned_ground_[l];
  }
  planned_ground_[l] = ground;
  if (!swings_[l]) {  // lift-off: start a swing from where the foot is
    swings_[l].emplace(feet_world[l], touchdown, gait_.swingTime(), swing_params_);
    liftoff_time_[l] = t - progress * gait_.swingTime();
    liftoff_point_[l] = feet_world[l];
    retries_[l] = 0;
    stumble_armed_[l] = false;
  }
  swings_[l]->setTouchdown(touchdown);
  if ((terrain_ != nullptr || retries_[l] > 0) && !frozen) limitApex(leg, touchdown, in, body_pitch);
  const double since_liftoff = t - liftoff_time_[l];
  target.stance = false;
  target.stance_progress = 0.0;
  target.swing_progress = progress;
  target.position_world = swings_[l]->position(since_liftoff);
  target.velocity_world = swings_[l]->velocity(since_liftoff);
  target.acceleration_world = swings_[l]->acceleration(since_liftoff);
  target.touchdown_world = touchdown;
}

bool FootstepPlanner::touchdownFrozen(double swing_progress) const {
  return terrain_ != nullptr && swing_progress >= kFreezeSwingProgress;
}

// The apex of a swing on terrain clears the ground between its start and its touchdown, and a retried
// swing clears what it met; both are capped below the hip by the folded leg, but never closer than
// kMinClearance above what they must clear (SwingTrajectory::setCeiling).
void FootstepPlanner::limitApex(Leg leg, const Vec3& touchdown, const planning::FootholdInput& in, double body_pitch) {
  const int l = legIndex(leg);
  const Vec3 down(0.0, 0.0, foot_radius_);
  double clearance = terrain_ != nullptr
                         ? terrain_->highestGroundBetween(swings_[l]->liftoff() - down, touchdown - down) + foot_radius_
                         : -std::numeric_limits<double>::infinity();
  if (retries_[l] > 0) clearance = std::max(clearance, stumble_clearance_[l]);
  swings_[l]->setClearance(clearance);
  const double hip_z = in.position_world.z() - footholds_.nominal(leg).x() * std::sin(body_pitch);
  swings_[l]->setCeiling(hip_z - kMinHipToFoot, kMinClearance);
}

gait::ContactFlags FootstepPlanner::stance() const {
  gait::ContactFlags flags{};
  for (Leg leg : kAllLegs) flags[legIndex(leg)] = targets_[legIndex(leg)].stance;
  return flags;
}

void FootstepPlanner::predictHorizon(double t, int horizon, double dt, const BodyMotion& body,
                                     gait::ContactTable& contacts,
                                     std::vector<std::array<Vec3, kNumLegs>>& feet) const {
  const double tg = gaitTime(t);
  if (halting_) return predictHalting(tg, horizon, dt, contacts, feet);
  contacts = gait_.contactTable(tg, horizon, dt);
  feet.assign(horizon, {});
  const planning::FootholdInput in = footholdInput(body);
  for (Leg leg : kAllLegs) {
    const int l = legIndex(leg);
    double cached_start = -1e300;  // consecutive steps of one future stance share its foothold
    Vec3 cached_foothold = Vec3::Zero();
    // A leg that touched down early stays on its foot until its scheduled stance.
    const double early_until = early_contact_[l] ? tg + gait_.timeToTouchdown(leg, tg) : tg;
    for (int k = 0; k < horizon; ++k) {
      if (k == 0 && late_contact_[l]) {  // assumed down by the next step; re-planned every update
        contacts[k][l] = false;
        feet[k][l] = targets_[l].touchdown_world;
        continue;
      }
      if (tg + (k + 0.5) * dt < early_until) {
        contacts[k][l] = true;
        feet[k][l] = stance_foot_world_[l];
        continue;
      }
      const double tk = tg + (k + 0.5) * dt;
      // Start of the stance that contains tk (if any): before now => the current foot.
      const double stance_start = tk - gait_.stanceProgress(leg, tk) * gait_.stanceTime();
      const bool same_stance = gait_.isStanding() || stance_start <= tg + 1e-9;
      if (!contacts[k][l] || (targets_[l].stance && same_stance)) {
        feet[k][l] = targets_[l].stance ? stance_foot_world_[l] : targets_[l].touchdown_world;
      } else {
        if (stance_start != cached_start) {
          cached_start = stance_start;
          cached_foothold = foothold(leg, in, std::max(0.0, stance_start - tg));
        }
        feet[k][l] = cached_foothold;
      }
    }
  }
}

// Halting: feet that are down stay down for the whole horizon; a swinging foot lands on its
// planned touchdown and stays there.
void FootstepPlanner::predictHalting(double tg, int horizon, double dt, gait::ContactTable& contacts,
                                     std::vector<std::array<Vec3, kNumLegs>>& feet) const {
  contacts.assign(horizon, {});
  feet.assign(horizon, {});
  for (Leg leg : kAllLegs) {
    const int l = legIndex(leg);
    const bool down = targets_[l].stance;
    const double touchdown_in = down ? 0.0 : gait_.timeToTouchdown(leg, tg);
    for (int k = 0; k < horizon; ++k) {
      contacts[k][l] = (k + 0.5) * dt >= touchdown_in;
      feet[k][l] = down ? stance_foot_world_[l] : targets_[l].touchdown_world;
    }
  }
}

void describe(SettingsVisitor& v, ContactDetectionSettings& s) {
  v.field("enabled", s.enabled,
          "a swing foot meeting the ground late in its swing becomes a stance foot at once (off: also no late "
          "descent and no stumble reflex)");
  v.field("force_threshold", s.force_threshold, {1.0, 200.0}, "N of measured foot force");
  v.field("min_swing_progress", s.min_swing_progress, {0.0, 1.0}, "share of the swing after which a contact counts");
  v.field("late_descent_speed", s.late_descent_speed, {0.0, 2.0},
          "m/s, a foot without ground at its touchdown keeps descending (0: off)");
  v.field("late_max_depth", s.late_max_depth, {0.0, 0.2}, "m below the planned touchdown a late foot descends to");
  v.field("late_max_time", s.late_max_time, {0.0, 0.5}, "s after its scheduled touchdown a late foot is a stance foot anyway");
  v.field("stumble_lift", s.stumble_lift, {0.0, 0.2},
          "m, a swing foot meeting something early in its swing lifts this far above it and retries (0: off)");
  v.field("stumble_max_retries", s.stumble_max_retries, {0, 10}, "retries per swing");
}

}  // namespace quietstep::planning
