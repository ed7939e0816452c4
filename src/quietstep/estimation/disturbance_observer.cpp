#include "quietstep/estimation/disturbance_observer.h"

#include <stdexcept>

namespace quietstep::estimation {

void describe(SettingsVisitor& v, DisturbanceObserverSettings& s) {
  v.field("enabled", s.enabled, "estimate the external force on the trunk");
  v.field("plan_with_force", s.plan_with_force,
          "the MPC and the WBIC plan with the estimate (false: only foothold.external_force_gain uses it)");
  v.field("bandwidth", s.bandwidth, {0.1, 50.0}, "1/s, how fast the estimate follows the force");
  v.field("max_force", s.max_force, {0.0, 500.0}, "N, the estimate's magnitude is clamped here");
}

DisturbanceObserver::DisturbanceObserver(double mass, DisturbanceObserverSettings settings)
    : settings_(settings), mass_(mass) {
  if (!(mass > 0.0)) throw std::invalid_argument("disturbance observer: the mass must be > 0");
}

void DisturbanceObserver::reset(const Vec3& velocity_world) {
  started_ = true;
  initial_momentum_ = mass_ * velocity_world;
  integral_.setZero();
  force_.setZero();
}

void DisturbanceObserver::update(double dt, const Vec3& velocity_world, const Vec3& foot_force_sum_world,
                                 const Vec3& gravity_world) {
  if (!started_) reset(velocity_world);
  if (!(dt > 0.0) || !velocity_world.allFinite() || !foot_force_sum_world.allFinite()) return;  // hold
  integral_ += (foot_force_sum_world + mass_ * gravity_world + force_) * dt;
  force_ = settings_.bandwidth * (mass_ * velocity_world - initial_momentum_ - integral_);
  const double norm = force_.norm();
  if (norm > settings_.max_force) force_ *= settings_.max_force / norm;
}

void DisturbanceObserver::hold(const Vec3& velocity_world) {
  if (!started_) reset(velocity_world);
  // Re-anchor the residual so that r = K (m v - m v0 - integral) equals the held estimate.
  if (velocity_world.allFinite() && settings_.bandwidth > 0.0)
    integral_ = mass_ * velocity_world - initial_momentum_ - force_ / settings_.bandwidth;
}

}  // namespace quietstep::estimation
