// DisturbanceObserver on a synthetic body: a point mass under gravity, foot forces and a constant
// external force, integrated exactly; the observer sees its velocity and the foot forces only.
#include <gtest/gtest.h>

#include <cmath>

#include "quietstep/estimation/disturbance_observer.h"

namespace quietstep::estimation {
namespace {

constexpr double kMass = 12.0;
constexpr double kDt = 0.002;
const Vec3 kGravity(0.0, 0.0, -9.81);

DisturbanceObserverSettings enabled(double bandwidth = 2.0) {
  DisturbanceObserverSettings s;
  s.enabled = true;
  s.bandwidth = bandwidth;
  return s;
}

// The feet hold the weight and push forward with `push`; `external` acts on top from t = 0.
struct PointMass {
  Vec3 velocity = Vec3(1.0, 0.0, 0.0);
  Vec3 feet(double t) const { return -kMass * kGravity + Vec3(3.0 * std::sin(5.0 * t), 0.0, 0.0); }
  void step(double t, const Vec3& external) { velocity += (feet(t) + kMass * kGravity + external) / kMass * kDt; }
};

TEST(DisturbanceObserver, FollowsAConstantForceWithAFirstOrderLag) {
  DisturbanceObserver obs(kMass, enabled(2.0));
  PointMass body;
  obs.reset(body.velocity);
  const Vec3 drag(-17.7, 0.0, 17.7);  // the handler's 25 N at 45 degrees
  double t = 0.0;
  for (; t < 0.5 - 1e-9; t += kDt) {
    body.step(t, drag);
    obs.update(kDt, body.velocity, body.feet(t), kGravity);
  }
  // One time constant (1 / bandwidth = 0.5 s): 1 - 1/e of the step.
  EXPECT_NEAR(obs.force().x() / drag.x(), 1.0 - std::exp(-1.0), 0.01);
  for (; t < 5.0; t += kDt) {
    body.step(t, drag);
    obs.update(kDt, body.velocity, body.feet(t), kGravity);
  }
  EXPECT_LT((obs.force() - drag).norm(), 0.01 * drag.norm());
}

TEST(DisturbanceObserver, SeesNothingWhenTheFeetExplainTheMotion) {
  DisturbanceObserver obs(kMass, enabled(5.0));
  PointMass body;
  obs.reset(body.velocity);
  for (double t = 0.0; t < 3.0; t += kDt) {
    body.step(t, Vec3::Zero());
    obs.update(kDt, body.velocity, body.feet(t), kGravity);
  }
  EXPECT_LT(obs.force().norm(), 1e-6);
}

TEST(DisturbanceObserver, ClampsItsEstimateAndIsZeroWhenDisabled) {
  DisturbanceObserverSettings s = enabled(10.0);
  s.max_force = 30.0;
  DisturbanceObserver obs(kMass, s);
  PointMass body;
  obs.reset(body.velocity);
  for (double t = 0.0; t < 2.0; t += kDt) {
    body.step(t, Vec3(100.0, 0.0, 0.0));
    obs.update(kDt, body.velocity, body.feet(t), kGravity);
  }
  EXPECT_NEAR(obs.force().norm(), 30.0, 1e-9);
  DisturbanceObserver off(kMass, DisturbanceObserverSettings{});  // the default: off
  off.update(kDt, Vec3(5.0, 0.0, 0.0), Vec3::Zero(), kGravity);
  EXPECT_EQ(off.force(), Vec3::Zero());
}

// While the measurements are not trusted the estimate stays; afterwards it goes on from there
// without a jump (the momentum balance was re-anchored).
TEST(DisturbanceObserver, HoldKeepsTheEstimateAndResumesWithoutAJump) {
  DisturbanceObserver obs(kMass, enabled(2.0));
  PointMass body;
  obs.reset(body.velocity);
  const Vec3 drag(-20.0, 0.0, 0.0);
  double t = 0.0;
  for (; t < 4.0; t += kDt) {
    body.step(t, drag);
    obs.update(kDt, body.velocity, body.feet(t), kGravity);
  }
  const Vec3 before = obs.force();
  for (; t < 4.3; t += kDt) {  // a foot slides: velocity jumps, the feet's forces are wrong
    body.velocity += Vec3(0.01, 0.0, 0.0);
    obs.hold(body.velocity);
  }
  EXPECT_EQ(obs.force(), before);
  body.step(t, drag);
  obs.update(kDt, body.velocity, body.feet(t), kGravity);
  EXPECT_LT((obs.force() - before).norm(), 0.1);
}

TEST(DisturbanceObserver, NonFiniteInputHoldsAndABadMassIsRejected) {
  DisturbanceObserver obs(kMass, enabled());
  obs.reset(Vec3::Zero());
  obs.update(kDt, Vec3(std::nan(""), 0.0, 0.0), Vec3::Zero(), kGravity);
  EXPECT_TRUE(obs.force().allFinite());
  EXPECT_THROW(DisturbanceObserver(0.0), std::invalid_argument);
}

}  // namespace
}  // namespace quietstep::estimation
