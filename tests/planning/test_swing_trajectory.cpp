// Swing trajectory: derivatives against finite differences, boundary and apex conditions, and
// hand-computed smoothstep values.
#include "quietstep/planning/swing_trajectory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace quietstep::planning {
namespace {

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct SwingCase {
  Vec3 liftoff, touchdown;
  double duration;
  SwingSettings params;
};

std::vector<SwingCase> cases() {
  return {
      {Vec3(0.10, -0.05, 0.02), Vec3(0.25, 0.03, -0.01), 0.30, SwingSettings{0.08, 0.35}},  // step down
      {Vec3(-0.2, 0.13, 0.00), Vec3(-0.1, 0.10, 0.06), 0.25, SwingSettings{0.06, 0.5}},     // step up
      {Vec3(1.0, 2.0, 0.00), Vec3(0.9, 2.05, 0.00), 0.40, SwingSettings{0.10, 0.2}},        // backwards
      {Vec3(0.0, 0.0, 0.00), Vec3(0.0, 0.00, 0.00), 0.18, SwingSettings{0.05, 0.8}},        // in place
  };
}

SwingTrajectory make(const SwingCase& c) {
  return SwingTrajectory(c.liftoff, c.touchdown, c.duration, c.params);
}

double apexZ(const SwingCase& c) { return std::max(c.liftoff.z(), c.touchdown.z()) + c.params.apex_height; }
double apexTime(const SwingCase& c) { return c.params.lift_fraction * c.duration; }

// Bounds on the third and fourth derivatives of the quintic smoothstep on [0, 1]:
// s''' = 60 (1 - 6u + 6u^2) has |s'''| <= 60, s'''' = 360 (2u - 1) has |s''''| <= 360.
// Per axis, the n-th time derivative of a segment of rise `delta` over `span` is delta s^(n) / span^n.
double maxDerivative(const SwingCase& c, int order) {
  const double bound = order == 3 ? 60.0 : 360.0;
  const double t_up = apexTime(c);
  const double t_down = c.duration - t_up;
  const double xy = (c.touchdown - c.liftoff).head<2>().cwiseAbs().maxCoeff() / std::pow(c.duration, order);
  const double up = (apexZ(c) - c.liftoff.z()) / std::pow(t_up, order);
  const double down = (apexZ(c) - c.touchdown.z()) / std::pow(t_down, order);
  return bound * std::max({xy, up, down});
}

TEST(SwingTrajectory, VelocityMatchesCentralDifferenceOfPosition) {
  constexpr double h = 1e-5;
  for (const SwingCase& c : cases()) {
    const SwingTrajectory swing = make(c);
    // Truncation h^2/6 max|p'''| plus rounding of the position difference (~1e-16 m / h).
    const double tol = h * h / 6.0 * maxDerivative(c, 3) + 1e-10;
    for (int k = 0; k < 400; ++k) {
      const double t = h + (c.duration - 2.0 * h) * (k + 0.5) / 400.0;
      const Vec3 fd = (swing.position(t + h) - swing.position(t - h)) / (2.0 * h);
      ASSERT_LT((swing.velocity(t) - fd).cwiseAbs().maxCoeff(), tol) << "t=" << t;
    }
  }
}

TEST(SwingTrajectory, AccelerationMatchesCentralDifferenceOfVelocity) {
  constexpr double h = 1e-5;
  for (const SwingCase& c : cases()) {
    const SwingTrajectory swing = make(c);
    const double tol = h * h / 6.0 * maxDerivative(c, 4) + 1e-9;
    for (int k = 0; k < 400; ++k) {
      const double t = h + (c.duration - 2.0 * h) * (k + 0.5) / 400.0;
      // The jerk jumps at the apex (as at the ends), where the central difference is only O(h).
      if (std::abs(t - apexTime(c)) < 2.0 * h) continue;
      const Vec3 fd = (swing.velocity(t + h) - swing.velocity(t - h)) / (2.0 * h);
      ASSERT_LT((swing.acceleration(t) - fd).cwiseAbs().maxCoeff(), tol) << "t=" << t;
    }
  }
}

TEST(SwingTrajectory, EndpointsExactWithZeroVelocityAndAcceleration) {
  for (const SwingCase& c : cases()) {
    const SwingTrajectory swing = make(c);
    EXPECT_EQ(swing.position(0.0), c.liftoff);
    EXPECT_EQ(swing.position(c.duration), c.touchdown);
    for (const double t : {0.0, c.duration}) {
      EXPECT_EQ(swing.velocity(t), Vec3::Zero()) << t;
      EXPECT_EQ(swing.acceleration(t), Vec3::Zero()) << t;
    }
    EXPECT_EQ(swing.duration(), c.duration);
    EXPECT_EQ(swing.liftoff(), c.liftoff);
    EXPECT_EQ(swing.touchdown(), c.touchdown);
  }
}

TEST(SwingTrajectory, TimeIsClampedOutsideTheSwing) {
  const SwingCase c = cases().front();
  const SwingTrajectory swing = make(c);
  const double inf = std::numeric_limits<double>::infinity();
  for (const double t : {-1.0, -1e-9, -inf}) {
    EXPECT_EQ(swing.position(t), c.liftoff);
    EXPECT_EQ(swing.velocity(t), Vec3::Zero());
    EXPECT_EQ(swing.acceleration(t), Vec3::Zero());
  }
  for (const double t : {c.duration + 1e-9, c.duration + 5.0, inf}) {
    EXPECT_EQ(swing.position(t), c.touchdown);
    EXPECT_EQ(swing.velocity(t), Vec3::Zero());
    EXPECT_EQ(swing.acceleration(t), Vec3::Zero());
  }
}

TEST(SwingTrajectory, ApexReachedAtLiftFractionAndIsTheMaximum) {
  for (const SwingCase& c : cases()) {
    const SwingTrajectory swing = make(c);
    const double t_apex = apexTime(c);
    EXPECT_NEAR(swing.position(t_apex).z(), apexZ(c), 1e-15);
    EXPECT_EQ(swing.velocity(t_apex).z(), 0.0);
    EXPECT_EQ(swing.acceleration(t_apex).z(), 0.0);
    // z rises strictly before the apex and falls strictly after it.
    double previous = swing.position(0.0).z();
    for (int k = 1; k <= 1000; ++k) {
      const double t = c.duration * k / 1000.0;
      const double z = swing.position(t).z();
      if (t < t_apex - 1e-12) {
        ASSERT_GT(z, previous) << t;
      } else if (t > t_apex + c.duration / 1000.0) {
        ASSERT_LT(z, previous) << t;
      }
      ASSERT_LE(z, apexZ(c) + 1e-15);
      previous = z;
    }
  }
}

TEST(SwingTrajectory, ContinuousAcrossTheApex) {
  for (const SwingCase& c : cases()) {
    const SwingTrajectory swing = make(c);
    const double t_apex = apexTime(c);
    const double e = 1e-9;
    const double jerk = maxDerivative(c, 3);
    // Velocity and acceleration vanish in z at the apex, so over e: dp ~ e^3 j, dv ~ e^2 j, da ~ e j.
    EXPECT_LT(std::abs((swing.position(t_apex + e) - swing.position(t_apex - e)).z()), 1e-14);
    EXPECT_LT(std::abs((swing.velocity(t_apex + e) - swing.velocity(t_apex - e)).z()), 1e-12);
    EXPECT_LT(std::abs((swing.acceleration(t_apex + e) - swing.acceleration(t_apex - e)).z()),
              2.0 * e * jerk);
    // x and y are one smooth curve through the apex.
    EXPECT_LT((swing.velocity(t_apex + e) - swing.velocity(t_apex - e)).head<2>().norm(), 2.0 * e * jerk);
  }
}

TEST(SwingTrajectory, MatchesHandComputedSmoothstepValues) {
  const SwingCase c = cases().front();
  const SwingTrajectory swing = make(c);
  const Vec3 delta = c.touchdown - c.liftoff;
  const double T = c.duration;
  // s(1/4) = 10/64 - 15/256 + 6/1024 = 0.103515625, s(1/2) = 1/2, s'(1/2) = 15/8.
  EXPECT_NEAR(swing.position(0.25 * T).x(), c.liftoff.x() + 0.103515625 * delta.x(), 1e-15);
  EXPECT_NEAR(swing.position(0.5 * T).y(), c.liftoff.y() + 0.5 * delta.y(), 1e-15);
  EXPECT_NEAR(swing.velocity(0.5 * T).x(), 1.875 * delta.x() / T, 1e-13);
  EXPECT_NEAR(swing.acceleration(0.5 * T).y(), 0.0, 1e-12);  // inflection of the xy curve
  // Peak |s''| = 10 sqrt(3) / 3 at u = (3 - sqrt(3)) / 6.
  const double u_peak = (3.0 - std::sqrt(3.0)) / 6.0;
  EXPECT_NEAR(swing.acceleration(u_peak * T).x(), 10.0 * std::sqrt(3.0) / 3.0 * delta.x() / (T * T), 1e-12);
  // z halfway up the rise: z0 + (apex - z0) / 2.
  const double t_half_up = 0.5 * apexTime(c);
  EXPECT_NEAR(swing.position(t_half_up).z(), 0.5 * (c.liftoff.z() + apexZ(c)), 1e-15);
  EXPECT_NEAR(swing.velocity(t_half_up).z(), 1.875 * (apexZ(c) - c.liftoff.z()) / apexTime(c), 1e-13);
  // And halfway down.
  const double t_half_down = 0.5 * (apexTime(c) + T);
  EXPECT_NEAR(swing.position(t_half_down).z(), 0.5 * (c.touchdown.z() + apexZ(c)), 1e-15);
  EXPECT_NEAR(swing.velocity(t_half_down).z(), 1.875 * (c.touchdown.z() - apexZ(c)) / (T - apexTime(c)),
              1e-13);
}

TEST(SwingTrajectory, SetTouchdownEqualsAFreshTrajectory) {
  const SwingCase c = cases().front();
  SwingTrajectory swing = make(c);
  const Vec3 moved(0.31, 0.07, 0.05);  // higher than lift-off: the apex moves up with it
  swing.setTouchdown(moved);
  EXPECT_EQ(swing.touchdown(), moved);
  EXPECT_EQ(swing.liftoff(), c.liftoff);
  const SwingTrajectory fresh(c.liftoff, moved, c.duration, c.params);
  for (int k = 0; k <= 100; ++k) {
    const double t = c.duration * k / 100.0;
    ASSERT_EQ(swing.position(t), fresh.position(t));
    ASSERT_EQ(swing.velocity(t), fresh.velocity(t));
    ASSERT_EQ(swing.acceleration(t), fresh.acceleration(t));
  }
  EXPECT_EQ(swing.position(0.0), c.liftoff);
  EXPECT_EQ(swing.position(c.duration), moved);
  EXPECT_NEAR(swing.position(apexTime(c)).z(), moved.z() + c.params.apex_height, 1e-15);
}

template <typename F>
void expectInvalid(F f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning " << part;
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr(part));
  }
}

TEST(SwingTrajectory, InvalidArgumentsThrow) {
  const Vec3 a(0.0, 0.0, 0.0);
  const Vec3 b(0.1, 0.0, 0.0);
  const double inf = std::numeric_limits<double>::infinity();
  expectInvalid([&] { SwingTrajectory(a, b, 0.0, SwingSettings{}); }, "duration");
  expectInvalid([&] { SwingTrajectory(a, b, -0.2, SwingSettings{}); }, "duration");
  expectInvalid([&] { SwingTrajectory(a, b, inf, SwingSettings{}); }, "duration");
  expectInvalid([&] { SwingTrajectory(a, b, 0.2, SwingSettings{0.0, 0.35}); }, "apex_height");
  expectInvalid([&] { SwingTrajectory(a, b, 0.2, SwingSettings{-0.05, 0.35}); }, "apex_height");
  expectInvalid([&] { SwingTrajectory(a, b, 0.2, SwingSettings{kNaN, 0.35}); }, "apex_height");
  expectInvalid([&] { SwingTrajectory(a, b, 0.2, SwingSettings{0.08, 0.0}); }, "lift_fraction");
  expectInvalid([&] { SwingTrajectory(a, b, 0.2, SwingSettings{0.08, 1.0}); }, "lift_fraction");
  expectInvalid([&] { SwingTrajectory(a, b, 0.2, SwingSettings{0.08, kNaN}); }, "lift_fraction");
  expectInvalid([&] { SwingTrajectory(Vec3(kNaN, 0.0, 0.0), b, 0.2, SwingSettings{}); }, "liftoff_world");
  expectInvalid([&] { SwingTrajectory(a, Vec3(0.0, inf, 0.0), 0.2, SwingSettings{}); }, "touchdown_world");
  SwingTrajectory swing(a, b, 0.2, SwingSettings{});
  expectInvalid([&] { swing.setTouchdown(Vec3(0.0, 0.0, kNaN)); }, "touchdown_world");
  EXPECT_EQ(swing.touchdown(), b);  // a rejected re-plan leaves the trajectory unchanged
  expectInvalid([&] { swing.position(kNaN); }, "t");
}

// Terrain clearance raises the apex; a ceiling caps it but keeps a minimum clearance; on a step up
// x and y wait for step_up_delay; velocity and acceleration stay the derivatives of position.
TEST(SwingTrajectoryTerrain, ClearanceCeilingAndStepUpDelay) {
  SwingSettings p;
  p.step_up_delay = 0.15;
  SwingTrajectory s(Vec3(0, 0, 0.02), Vec3(0.3, 0, 0.15), 0.25, p);
  s.setClearance(0.17);
  EXPECT_NEAR(s.position(0.35 * 0.25).z(), 0.17 + 0.08, 1e-12);
  s.setCeiling(0.22, 0.03);
  EXPECT_NEAR(s.position(0.35 * 0.25).z(), 0.22, 1e-12);
  s.setCeiling(0.10, 0.03);  // below the terrain: the minimum clearance wins
  EXPECT_NEAR(s.position(0.35 * 0.25).z(), 0.17 + 0.03, 1e-12);
  // x waits for the first 15 % of the swing, then moves to the touchdown.
  EXPECT_NEAR(s.position(0.1 * 0.25).x(), 0.0, 1e-12);
  EXPECT_NEAR(s.position(0.25).x(), 0.3, 1e-12);
  EXPECT_NEAR(s.position(0.25).z(), 0.15, 1e-12);
  const double h = 1e-6;
  for (double t : {0.02, 0.05, 0.1, 0.15, 0.2, 0.24}) {
    const Vec3 fd_v = (s.position(t + h) - s.position(t - h)) / (2 * h);
    const Vec3 fd_a = (s.velocity(t + h) - s.velocity(t - h)) / (2 * h);
    EXPECT_LT((fd_v - s.velocity(t)).norm(), 1e-5) << t;
    EXPECT_LT((fd_a - s.acceleration(t)).norm(), 1e-3) << t;
  }
  // A step down does not wait.
  SwingTrajectory down(Vec3(0, 0, 0.15), Vec3(0.3, 0, 0.02), 0.25, p);
  EXPECT_GT(down.position(0.1 * 0.25).x(), 0.0);
  EXPECT_THROW(s.setClearance(std::nan("")), std::invalid_argument);
  SwingSettings bad;
  bad.step_up_delay = 0.4;  // not shorter than lift_fraction
  EXPECT_THROW(SwingTrajectory(Vec3::Zero(), Vec3::Zero(), 0.25, bad), std::invalid_argument);
}

// A landing: the descent arrives landing_height above the touchdown moving down at landing_speed,
// keeps that speed to landing_depth below it at the scheduled touchdown; position, velocity and
// acceleration stay continuous (velocity and acceleration the derivatives of position).
SwingSettings landing(double speed, double height, double depth) {
  SwingSettings s{0.08, 0.35};
  s.landing_speed = speed;
  s.landing_height = height;
  s.landing_depth = depth;
  return s;
}

TEST(SwingTrajectoryLanding, ArrivesAtTheLandingSpeedAndKeepsIt) {
  const Vec3 liftoff(0.0, 0.0, 0.02), touchdown(0.3, 0.02, 0.02);
  const double duration = 0.286, speed = 0.1, height = 0.005, depth = 0.004;
  const SwingTrajectory swing(liftoff, touchdown, duration, landing(speed, height, depth));
  const double landing_time = (height + depth) / speed;  // 0.09 s, under half the 0.186 s descent
  const double landing_start = duration - landing_time;
  EXPECT_NEAR(swing.position(landing_start).z(), touchdown.z() + height, 1e-12);
  EXPECT_NEAR(swing.position(duration).z(), touchdown.z() - depth, 1e-12);
  EXPECT_NEAR(swing.position(duration - depth / speed).z(), touchdown.z(), 1e-12);  // ground reached early
  for (const double t : {landing_start - 1e-9, landing_start + 1e-9, duration - 0.05, duration}) {
    EXPECT_NEAR(swing.velocity(t).z(), -speed, 1e-6) << t;
    EXPECT_NEAR(swing.acceleration(t).z(), 0.0, 1e-4) << t;
  }
  // x and y are those of the swing without a landing.
  const SwingTrajectory plain(liftoff, touchdown, duration, SwingSettings{0.08, 0.35});
  for (int k = 0; k <= 20; ++k) {
    const double t = duration * k / 20.0;
    EXPECT_EQ(swing.position(t).head<2>(), plain.position(t).head<2>()) << t;
  }
  // The approach never goes below where the landing starts before the landing does (no overshoot).
  for (int k = 0; k < 200; ++k) {
    const double t = 0.35 * duration + (landing_start - 0.35 * duration) * k / 200.0;
    ASSERT_GE(swing.position(t).z(), touchdown.z() + height - 1e-12) << t;
    ASSERT_LE(swing.velocity(t).z(), 1e-12) << t;
  }
}

TEST(SwingTrajectoryLanding, DerivativesMatchCentralDifferences) {
  constexpr double h = 1e-5;
  const double duration = 0.286;
  const SwingTrajectory swing(Vec3(0.0, 0.0, 0.02), Vec3(0.3, 0.02, 0.0), duration, landing(0.12, 0.006, 0.004));
  const double landing_start = duration - 0.01 / 0.12;
  for (int k = 0; k < 400; ++k) {
    const double t = h + (duration - 2.0 * h) * (k + 0.5) / 400.0;
    const Vec3 fd_velocity = (swing.position(t + h) - swing.position(t - h)) / (2.0 * h);
    ASSERT_LT((swing.velocity(t) - fd_velocity).cwiseAbs().maxCoeff(), 1e-6) << t;
    // The jerk jumps at the apex and where the landing starts: there the difference is only O(h).
    if (std::abs(t - 0.35 * duration) < 2.0 * h || std::abs(t - landing_start) < 2.0 * h) continue;
    const Vec3 fd_acceleration = (swing.velocity(t + h) - swing.velocity(t - h)) / (2.0 * h);
    ASSERT_LT((swing.acceleration(t) - fd_acceleration).cwiseAbs().maxCoeff(), 1e-3) << t;
  }
}

TEST(SwingTrajectoryLanding, AShortSwingLandsInHalfItsDescent) {
  // A 0.1 s retried swing has 65 ms of descent: the 0.13 s landing is cut to half of it (32.5 ms),
  // its height and depth in proportion.
  const double duration = 0.1, speed = 0.1, height = 0.005, depth = 0.008;
  const SwingTrajectory swing(Vec3(0.0, 0.0, 0.02), Vec3(0.05, 0.0, 0.02), duration, landing(speed, height, depth));
  const double landing_time = 0.5 * 0.65 * duration;
  const double share = speed * landing_time / (height + depth);
  EXPECT_NEAR(swing.position(duration - landing_time).z(), 0.02 + share * height, 1e-12);
  EXPECT_NEAR(swing.position(duration).z(), 0.02 - share * depth, 1e-12);
  EXPECT_NEAR(swing.velocity(duration - 0.5 * landing_time).z(), -speed, 1e-12);
}

TEST(SwingTrajectoryLanding, InvalidLandingSettingsThrow) {
  const Vec3 a(0.0, 0.0, 0.0), b(0.1, 0.0, 0.0);
  expectInvalid([&] { SwingTrajectory(a, b, 0.2, landing(-0.1, 0.005, 0.0)); }, "landing_speed");
  expectInvalid([&] { SwingTrajectory(a, b, 0.2, landing(kNaN, 0.005, 0.0)); }, "landing_speed");
  expectInvalid([&] { SwingTrajectory(a, b, 0.2, landing(0.1, 0.0, 0.0)); }, "landing_height");
  expectInvalid([&] { SwingTrajectory(a, b, 0.2, landing(0.1, 0.005, -0.001)); }, "landing_depth");
}

}  // namespace
}  // namespace quietstep::planning
