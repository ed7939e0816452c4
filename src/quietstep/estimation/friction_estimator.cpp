#include "quietstep/estimation/friction_estimator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace quietstep::estimation {

void describe(SettingsVisitor& v, FrictionEstimatorSettings& s) {
  v.field("enabled", s.enabled, "lower the friction coefficient of the MPC and the WBIC when a foot slips");
  v.field("margin", s.margin, {0.1, 1.0}, "estimate after a slip, as a share of the slip's force ratio");
  v.field("min_coefficient", s.min_coefficient, {0.02, 1.0}, "the estimate never goes below");
  v.field("hold_time", s.hold_time, {0.0, 60.0}, "s without a slip before the estimate recovers");
  v.field("recovery_rate", s.recovery_rate, {0.0, 10.0}, "per s, towards the profile's friction_coefficient");
  v.field("recovery_gains_time", s.recovery_gains_time, {0.0, 60.0},
          "s after a slip with the slip gains on stance legs");
  v.field("slippery_share", s.slippery_share, {0.0, 1.0},
          "the estimate below this share of friction_coefficient: slippery ground (the NMPC's slip weights)");
}

FrictionEstimator::FrictionEstimator(double nominal_coefficient, FrictionEstimatorSettings settings)
    : settings_(settings), nominal_(nominal_coefficient), coefficient_(nominal_coefficient) {
  if (!(nominal_coefficient > 0.0))
    throw std::invalid_argument("friction estimator: the nominal coefficient must be > 0");
}

void FrictionEstimator::reportSlip(double t, double force_ratio) {
  ++slips_;
  last_slip_time_ = t;
  if (!settings_.enabled || !std::isfinite(force_ratio)) return;
  const double grip = t - grip_time_ < settings_.hold_time ? grip_ : 0.0;
  const double lowered = std::min(coefficient_, settings_.margin * std::max(force_ratio, grip));
  coefficient_ = std::clamp(lowered, std::min(settings_.min_coefficient, nominal_), nominal_);
}

void FrictionEstimator::reportGrip(double t, double force_ratio) {
  if (!std::isfinite(force_ratio)) return;
  if (force_ratio >= grip_ || t - grip_time_ >= settings_.hold_time) {
    grip_ = force_ratio;
    grip_time_ = t;
  }
}

void FrictionEstimator::update(double t) {
  const double dt = updated_once_ ? std::max(0.0, t - last_update_time_) : 0.0;
  updated_once_ = true;
  last_update_time_ = t;
  if (t - last_slip_time_ >= settings_.hold_time)
    coefficient_ = std::min(nominal_, coefficient_ + settings_.recovery_rate * dt);
}

}  // namespace quietstep::estimation
