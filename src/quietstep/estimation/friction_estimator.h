#pragma once
// Online friction estimate: the coefficient the MPC's and the WBIC's friction pyramids use.
//
// It starts at the profile's friction_coefficient (an upper bound: the ground is never assumed
// grippier). A sliding foot's force ratio r (slip_detector.h: measured from the joint torques; a
// sliding contact is on its cone) is the ground's coefficient: the estimate drops to margin * r if
// that is lower, never below min_coefficient. The margin keeps the plans inside the real cone (a
// pyramid's corners reach sqrt(2) mu, and the plan between two updates is not exact). After hold_time without a slip it
// recovers towards the nominal value at recovery_rate, so ground that was slippery for a few steps (a wet tile, a
// plate) does not make the robot timid afterwards.
//
// A foot that holds a ratio without sliding bounds the coefficient from below (reportGrip). A slip
// at a much lower ratio (a lightly loaded foot, the torques' estimate of its force off while the
// leg swings through) contradicts that bound, so the estimate never drops below margin times the
// largest ratio held in the last hold_time. On the mu 0.3 floor, turning, this keeps the estimate
// near 0.2 where single light-foot slips took it to the 0.05 floor (docs/experiments.md, E4).
#include "quietstep/common/settings.h"

namespace quietstep::estimation {

struct FrictionEstimatorSettings {
  bool enabled = true;
  double margin = 0.8;  // of the slip's force ratio
  double min_coefficient = 0.05;
  double hold_time = 2.0;            // s without a slip before recovering
  double recovery_rate = 0.05;       // per s
  double recovery_gains_time = 0.5;  // s after a slip that the stance legs keep the slip gains
  // The ground counts as slippery (the NMPC plans with its slip weights) while the estimate is below
  // this share of the nominal value. A foot that slides at a ratio near the nominal one (a late foot
  // meeting the ground while still moving) says little about the ground and changes nothing else.
  double slippery_share = 0.75;
};
void describe(SettingsVisitor& v, FrictionEstimatorSettings& s);

class FrictionEstimator {
 public:
  FrictionEstimator(double nominal_coefficient, FrictionEstimatorSettings settings = {});
  // A foot slid at time t with tangential / normal force `force_ratio`.
  void reportSlip(double t, double force_ratio);
  // A loaded foot held `force_ratio` without sliding at time t (slip_detector.h heldRatio): a later
  // slip does not lower the estimate below margin times the largest such ratio of the last hold_time.
  void reportGrip(double t, double force_ratio);
  // Time passes (recovery); call once per tick.
  void update(double t);
  double coefficient() const { return coefficient_; }
  // A slip within the last recovery_gains_time (the controller stiffens the stance legs).
  bool recovering(double t) const { return t - last_slip_time_ < settings_.recovery_gains_time; }
  double nominal() const { return nominal_; }
  // The ground has proved clearly less grippy than assumed (coefficient < slippery_share * nominal).
  bool slippery() const { return coefficient_ < settings_.slippery_share * nominal_; }
  int slips() const { return slips_; }

 private:
  FrictionEstimatorSettings settings_;
  double nominal_;
  double coefficient_;
  double last_slip_time_ = -1e9;
  double last_update_time_ = 0.0;
  bool updated_once_ = false;
  int slips_ = 0;
  double grip_ = 0.0;  // the largest held ratio since grip_time_
  double grip_time_ = -1e9;
};

}  // namespace quietstep::estimation
