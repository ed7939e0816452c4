#include "quietstep/control/footstep_planner.h"

#include <cmath>

namespace quietstep::control {

FootstepPlanner::FootstepPlanner(gait::GaitSchedule gait, planning::SwingParams swing,
                                 planning::FootholdPlanner footholds, ContactDetection detection)
    : gait_(std::move(gait)), swing_params_(swing), footholds_(std::move(footholds)), detection_(detection) {}

void FootstepPlanner::reset(double t, const std::array<Vec3, kNumLegs>& feet_world) {
  gait_start_ = t;
  for (Leg leg : kAllLegs) {
    const int l = legIndex(leg);
    targets_[l] = LegTarget{};
    targets_[l].position_world = targets_[l].touchdown_world = feet_world[l];
    stance_foot_world_[l] = feet_world[l];
    swings_[l].reset();
    early_contact_[l] = false;
  }
}

void FootstepPlanner::setGait(gait::GaitSchedule gait, double t, const std::array<Vec3, kNumLegs>& feet_world) {
  gait_ = std::move(gait);
  reset(t, feet_world);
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
  return in;
}

void FootstepPlanner::enterStance(Leg leg, double progress, const Vec3& foot_world) {
  const int l = legIndex(leg);
  LegTarget& target = targets_[l];
  if (!target.stance) stance_foot_world_[l] = foot_world;  // touchdown: latch the foothold
  swings_[l].reset();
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

void FootstepPlanner::update(double t, const std::array<Vec3, kNumLegs>& feet_world, const Vec4& foot_force,
                             const BodyMotion& body) {
  const double tg = gaitTime(t);
  const planning::FootholdInput in = footholdInput(body);
  for (Leg leg : kAllLegs) {
    const int l = legIndex(leg);
    if (gait_.inStance(leg, tg)) {
      early_contact_[l] = false;
      enterStance(leg, gait_.stanceProgress(leg, tg), feet_world[l]);
      continue;
    }
    if (early_contact_[l] || touchedDownEarly(leg, tg, foot_force[l])) {
      early_contact_[l] = true;
      enterStance(leg, 0.0, feet_world[l]);
      continue;
    }
    LegTarget& target = targets_[l];
    const double remaining = gait_.timeToTouchdown(leg, tg);
    const Vec3 touchdown = footholds_.plan(leg, in, remaining);
    if (!swings_[l]) {  // lift-off: start a swing from where the foot is
      swings_[l].emplace(feet_world[l], touchdown, gait_.swingTime(), swing_params_);
      liftoff_time_[l] = t - gait_.swingProgress(leg, tg) * gait_.swingTime();
    }
    swings_[l]->setTouchdown(touchdown);
    const double since_liftoff = t - liftoff_time_[l];
    target.stance = false;
    target.stance_progress = 0.0;
    target.swing_progress = gait_.swingProgress(leg, tg);
    target.position_world = swings_[l]->position(since_liftoff);
    target.velocity_world = swings_[l]->velocity(since_liftoff);
    target.acceleration_world = swings_[l]->acceleration(since_liftoff);
    target.touchdown_world = touchdown;
  }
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
  contacts = gait_.contactTable(tg, horizon, dt);
  feet.assign(horizon, {});
  const planning::FootholdInput in = footholdInput(body);
  for (Leg leg : kAllLegs) {
    const int l = legIndex(leg);
    // A leg that touched down early stays on its foot until its scheduled stance.
    const double early_until = early_contact_[l] ? tg + gait_.timeToTouchdown(leg, tg) : tg;
    for (int k = 0; k < horizon; ++k) {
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
        feet[k][l] = footholds_.plan(leg, in, std::max(0.0, stance_start - tg));
      }
    }
  }
}

}  // namespace quietstep::control
