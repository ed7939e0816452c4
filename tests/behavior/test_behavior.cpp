// Tests of the behaviour state machine (every transition and every non-transition)
// and of the rate-limited velocity command filter.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "quietstep/behavior/behavior_fsm.h"
#include "quietstep/behavior/velocity_command.h"

namespace quietstep::behavior {
namespace {

constexpr double kMinStand = 0.5;

BehaviorInputs none() { return {}; }
BehaviorInputs start() {
  BehaviorInputs in;
  in.start_requested = true;
  return in;
}
BehaviorInputs standUpDone() {
  BehaviorInputs in;
  in.stand_up_done = true;
  return in;
}
BehaviorInputs walk() {
  BehaviorInputs in;
  in.walk_requested = true;
  return in;
}
BehaviorInputs stop() {
  BehaviorInputs in;
  in.stop_requested = true;
  return in;
}
BehaviorInputs fault() {
  BehaviorInputs in;
  in.fault = true;
  return in;
}
// Every input set except the fault (which has its own tests).
BehaviorInputs everythingButFault() {
  BehaviorInputs in;
  in.start_requested = in.stand_up_done = in.walk_requested = in.stop_requested = true;
  return in;
}

BehaviorFsm fsm() { return BehaviorFsm(BehaviorSettings{kMinStand}); }

// Drives a fresh FSM to `mode`; returns the time it entered that mode. The times are
// binary fractions so that the min_stand_time comparisons are exact.
double driveTo(BehaviorFsm& f, Mode mode) {
  double t = 0.0;
  if (mode == Mode::kPassive) return t;
  EXPECT_TRUE(f.update(t += 0.25, start()));
  if (mode == Mode::kStandUp) return t;
  EXPECT_TRUE(f.update(t += 1.0, standUpDone()));
  if (mode == Mode::kStand) return t;
  if (mode == Mode::kWalk) {
    EXPECT_TRUE(f.update(t += kMinStand, walk()));
    return t;
  }
  EXPECT_TRUE(f.update(t += 0.25, fault()));  // damping
  return t;
}

TEST(BehaviorFsm, StartsPassive) {
  const BehaviorFsm f = fsm();
  EXPECT_EQ(f.mode(), Mode::kPassive);
}

TEST(BehaviorFsm, PassiveNeedsStart) {
  BehaviorFsm f = fsm();
  BehaviorInputs others = everythingButFault();
  others.start_requested = false;
  EXPECT_FALSE(f.update(0.1, none()));
  EXPECT_FALSE(f.update(0.2, others));
  EXPECT_EQ(f.mode(), Mode::kPassive);
  EXPECT_TRUE(f.update(0.3, start()));
  EXPECT_EQ(f.mode(), Mode::kStandUp);
  EXPECT_DOUBLE_EQ(f.modeStartTime(), 0.3);
}

TEST(BehaviorFsm, FaultWhilePassiveStaysPassive) {
  BehaviorFsm f = fsm();
  EXPECT_FALSE(f.update(0.1, fault()));
  EXPECT_EQ(f.mode(), Mode::kPassive);
  // Not even a start request leaves passive while the fault is present.
  BehaviorInputs in = start();
  in.fault = true;
  EXPECT_FALSE(f.update(0.2, in));
  EXPECT_EQ(f.mode(), Mode::kPassive);
  // Once the fault clears, start works.
  EXPECT_TRUE(f.update(0.3, start()));
  EXPECT_EQ(f.mode(), Mode::kStandUp);
}

TEST(BehaviorFsm, StandUpGoesToStandOnlyWhenDone) {
  BehaviorFsm f = fsm();
  driveTo(f, Mode::kStandUp);
  BehaviorInputs others = everythingButFault();
  others.stand_up_done = false;
  EXPECT_FALSE(f.update(5.0, none()));
  EXPECT_FALSE(f.update(6.0, others));
  EXPECT_EQ(f.mode(), Mode::kStandUp);
  EXPECT_TRUE(f.update(7.0, standUpDone()));
  EXPECT_EQ(f.mode(), Mode::kStand);
  EXPECT_DOUBLE_EQ(f.modeStartTime(), 7.0);
}

TEST(BehaviorFsm, StandGoesToWalkOnlyAfterMinStandTime) {
  BehaviorFsm f = fsm();
  const double t_stand = driveTo(f, Mode::kStand);
  EXPECT_FALSE(f.update(t_stand, walk()));
  EXPECT_FALSE(f.update(t_stand + 0.999 * kMinStand, walk()));
  EXPECT_EQ(f.mode(), Mode::kStand);
  EXPECT_TRUE(f.update(t_stand + kMinStand, walk()));
  EXPECT_EQ(f.mode(), Mode::kWalk);
  EXPECT_DOUBLE_EQ(f.modeStartTime(), t_stand + kMinStand);
}

TEST(BehaviorFsm, StandStaysWithoutWalkRequest) {
  BehaviorFsm f = fsm();
  const double t_stand = driveTo(f, Mode::kStand);
  BehaviorInputs others = everythingButFault();
  others.walk_requested = false;
  EXPECT_FALSE(f.update(t_stand + 10.0, none()));
  EXPECT_FALSE(f.update(t_stand + 11.0, others));
  EXPECT_EQ(f.mode(), Mode::kStand);
}

TEST(BehaviorFsm, StopWinsOverWalkInStand) {
  BehaviorFsm f = fsm();
  const double t_stand = driveTo(f, Mode::kStand);
  BehaviorInputs in = walk();
  in.stop_requested = true;
  EXPECT_FALSE(f.update(t_stand + 10.0, in));
  EXPECT_EQ(f.mode(), Mode::kStand);
}

TEST(BehaviorFsm, WalkGoesToStandOnStop) {
  BehaviorFsm f = fsm();
  const double t_walk = driveTo(f, Mode::kWalk);
  BehaviorInputs others = everythingButFault();
  others.stop_requested = false;
  EXPECT_FALSE(f.update(t_walk + 1.0, none()));
  EXPECT_FALSE(f.update(t_walk + 2.0, others));
  EXPECT_EQ(f.mode(), Mode::kWalk);
  EXPECT_TRUE(f.update(t_walk + 3.0, stop()));
  EXPECT_EQ(f.mode(), Mode::kStand);
  EXPECT_DOUBLE_EQ(f.modeStartTime(), t_walk + 3.0);
}

TEST(BehaviorFsm, MinStandTimeRestartsAfterWalking) {
  BehaviorFsm f = fsm();
  const double t_walk = driveTo(f, Mode::kWalk);
  const double t_stand = t_walk + 2.0;
  ASSERT_TRUE(f.update(t_stand, stop()));
  // The settle time counts from re-entering stand, not from the first stand.
  EXPECT_FALSE(f.update(t_stand + 0.5 * kMinStand, walk()));
  EXPECT_EQ(f.mode(), Mode::kStand);
  EXPECT_TRUE(f.update(t_stand + kMinStand, walk()));
  EXPECT_EQ(f.mode(), Mode::kWalk);
}

TEST(BehaviorFsm, FaultFromStandUpStandAndWalkGoesToDamping) {
  for (Mode from : {Mode::kStandUp, Mode::kStand, Mode::kWalk}) {
    BehaviorFsm f = fsm();
    const double t = driveTo(f, from) + 0.01;
    ASSERT_EQ(f.mode(), from);
    // The fault wins even when other inputs would request a transition.
    BehaviorInputs in = everythingButFault();
    in.fault = true;
    EXPECT_TRUE(f.update(t, in)) << toString(from);
    EXPECT_EQ(f.mode(), Mode::kDamping) << toString(from);
    EXPECT_DOUBLE_EQ(f.modeStartTime(), t);
  }
}

TEST(BehaviorFsm, DampingIsTerminal) {
  BehaviorFsm f = fsm();
  const double t_damping = driveTo(f, Mode::kDamping);
  ASSERT_EQ(f.mode(), Mode::kDamping);
  double t = t_damping;
  for (const BehaviorInputs& in : {none(), start(), standUpDone(), walk(), stop(), fault(), everythingButFault()}) {
    EXPECT_FALSE(f.update(t += 1.0, in));
    EXPECT_EQ(f.mode(), Mode::kDamping);
  }
  // A repeated fault does not re-enter damping (its start time stays).
  EXPECT_DOUBLE_EQ(f.modeStartTime(), t_damping);
}

TEST(BehaviorFsm, ModeNames) {
  EXPECT_EQ(toString(Mode::kPassive), "passive");
  EXPECT_EQ(toString(Mode::kStandUp), "stand_up");
  EXPECT_EQ(toString(Mode::kStand), "stand");
  EXPECT_EQ(toString(Mode::kWalk), "walk");
  EXPECT_EQ(toString(Mode::kDamping), "damping");
}

// ---- Velocity command filter ----

constexpr double kDt = 0.002;

VelocityLimits testLimits() {
  VelocityLimits l;
  l.max_vx = 1.5;
  l.max_vy = 0.5;
  l.max_yaw_rate = 2.0;
  l.max_accel = 0.5;
  l.max_yaw_accel = 3.0;
  return l;
}

planning::VelocityCommand cmd(double vx, double vy, double wz) {
  planning::VelocityCommand c;
  c.vx = vx;
  c.vy = vy;
  c.yaw_rate = wz;
  return c;
}

TEST(VelocityCommandFilter, StartsAtZero) {
  const VelocityCommandFilter f(testLimits());
  EXPECT_EQ(f.current().vx, 0.0);
  EXPECT_EQ(f.current().vy, 0.0);
  EXPECT_EQ(f.current().yaw_rate, 0.0);
}

TEST(VelocityCommandFilter, NeverChangesFasterThanTheLimits) {
  const VelocityLimits l = testLimits();
  VelocityCommandFilter f(l);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::uniform_int_distribution<int> hold(1, 400);
  planning::VelocityCommand target;
  int remaining = 0;
  bool saturated_once = false;
  for (int k = 0; k < 20000; ++k) {
    if (remaining-- <= 0) {  // random steps in the target, held for a random time
      target = cmd(u(rng), u(rng), u(rng));
      remaining = hold(rng);
    }
    const planning::VelocityCommand before = f.current();
    const planning::VelocityCommand after = f.update(target, kDt);
    const double tiny = 1e-12;
    EXPECT_LE(std::abs(after.vx - before.vx), l.max_accel * kDt + tiny);
    EXPECT_LE(std::abs(after.vy - before.vy), l.max_accel * kDt + tiny);
    EXPECT_LE(std::abs(after.yaw_rate - before.yaw_rate), l.max_yaw_accel * kDt + tiny);
    EXPECT_LE(std::abs(after.vx), l.max_vx + tiny);
    EXPECT_LE(std::abs(after.vy), l.max_vy + tiny);
    EXPECT_LE(std::abs(after.yaw_rate), l.max_yaw_rate + tiny);
    saturated_once = saturated_once || std::abs(after.vx - before.vx) > 0.99 * l.max_accel * kDt;
  }
  EXPECT_TRUE(saturated_once) << "the random targets never exercised the rate limit";
}

TEST(VelocityCommandFilter, ConvergesInTheExpectedTime) {
  const VelocityLimits l = testLimits();
  VelocityCommandFilter f(l);
  const planning::VelocityCommand target = cmd(1.0, -0.3, 1.2);
  // vx: 1.0 / 0.5 = 2 s = 1000 steps; vy: 0.3 / 0.5 = 0.6 s = 300 steps; yaw: 1.2 / 3 = 0.4 s = 200 steps.
  const int n_vx = 1000, n_vy = 300, n_yaw = 200;
  std::vector<planning::VelocityCommand> after(1);  // after[k]: the command after k steps
  for (int k = 1; k <= n_vx + 1; ++k) after.push_back(f.update(target, kDt));
  // One step before the end of each ramp it is still short by about a step; one after, exactly there.
  EXPECT_LT(after[n_yaw - 1].yaw_rate, target.yaw_rate - 0.5 * l.max_yaw_accel * kDt);
  EXPECT_EQ(after[n_yaw + 1].yaw_rate, target.yaw_rate);
  EXPECT_GT(after[n_vy - 1].vy, target.vy + 0.5 * l.max_accel * kDt);
  EXPECT_EQ(after[n_vy + 1].vy, target.vy);
  EXPECT_LT(after[n_vx - 1].vx, target.vx - 0.5 * l.max_accel * kDt);
  // Halfway the ramp is linear: v = a t.
  EXPECT_NEAR(after[n_vx / 2].vx, l.max_accel * (n_vx / 2) * kDt, 1e-9);
  EXPECT_EQ(f.current().vx, target.vx);
  EXPECT_EQ(f.current().vy, target.vy);
  EXPECT_EQ(f.current().yaw_rate, target.yaw_rate);
  // And stays there.
  for (int k = 0; k < 10; ++k) f.update(target, kDt);
  EXPECT_EQ(f.current().vx, target.vx);
}

TEST(VelocityCommandFilter, ClampsTargetsToTheLimits) {
  const VelocityLimits l = testLimits();
  VelocityCommandFilter f(l);
  for (int k = 0; k < 5000; ++k) f.update(cmd(10.0, -10.0, 50.0), kDt);
  EXPECT_EQ(f.current().vx, l.max_vx);
  EXPECT_EQ(f.current().vy, -l.max_vy);
  EXPECT_EQ(f.current().yaw_rate, l.max_yaw_rate);
  for (int k = 0; k < 10000; ++k) f.update(cmd(-10.0, 10.0, -50.0), kDt);
  EXPECT_EQ(f.current().vx, -l.max_vx);
  EXPECT_EQ(f.current().vy, l.max_vy);
  EXPECT_EQ(f.current().yaw_rate, -l.max_yaw_rate);
}

TEST(VelocityCommandFilter, NanTargetsCountAsZero) {
  const VelocityLimits l = testLimits();
  VelocityCommandFilter f(l);
  for (int k = 0; k < 5000; ++k) f.update(cmd(1.0, 0.4, -1.0), kDt);
  ASSERT_EQ(f.current().vx, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // One step towards zero at the rate limit, not a jump and not NaN.
  const planning::VelocityCommand c = f.update(cmd(nan, nan, nan), kDt);
  EXPECT_NEAR(c.vx, 1.0 - l.max_accel * kDt, 1e-12);
  EXPECT_NEAR(c.vy, 0.4 - l.max_accel * kDt, 1e-12);
  EXPECT_NEAR(c.yaw_rate, -1.0 + l.max_yaw_accel * kDt, 1e-12);
  for (int k = 0; k < 5000; ++k) f.update(cmd(nan, nan, nan), kDt);
  EXPECT_EQ(f.current().vx, 0.0);
  EXPECT_EQ(f.current().vy, 0.0);
  EXPECT_EQ(f.current().yaw_rate, 0.0);
}

TEST(VelocityCommandFilter, ResetReturnsToZero) {
  VelocityCommandFilter f(testLimits());
  for (int k = 0; k < 100; ++k) f.update(cmd(1.0, 0.3, 1.0), kDt);
  ASSERT_GT(f.current().vx, 0.0);
  f.reset();
  EXPECT_EQ(f.current().vx, 0.0);
  EXPECT_EQ(f.current().vy, 0.0);
  EXPECT_EQ(f.current().yaw_rate, 0.0);
}

}  // namespace
}  // namespace quietstep::behavior
