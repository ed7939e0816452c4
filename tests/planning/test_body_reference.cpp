// Body reference: finite-difference consistency, circle geometry, an independent quadrature
// of the velocity, the small-yaw-rate limit and the trajectory sampling.
#include "quietstep/planning/body_reference.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace quietstep::planning {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

BodyReferencePoint startPose() {
  BodyReferencePoint s;
  s.position_world = Vec3(0.4, -1.2, 0.29);
  s.yaw = 0.7;
  s.velocity_world = Vec3(9.0, 9.0, 9.0);  // must be ignored
  s.yaw_rate = 5.0;                        // must be ignored
  return s;
}

// Independent reference: composite Simpson quadrature, in long double, of the world velocity
// Rz(yaw0 + w tau) (vx, vy) over [0, t]. Its error, (t/n)^4 t |v| w^4 / 180, is below 4e-16 m
// for the largest case here (t = 3.7 s, w = 2.5 rad/s).
Vec3 quadraturePosition(const BodyReferencePoint& start, const VelocityCommand& cmd, double t) {
  constexpr int n = 20000;  // even
  const long double h = static_cast<long double>(t) / n;
  long double sx = 0.0L, sy = 0.0L;
  for (int i = 0; i <= n; ++i) {
    const long double weight = (i == 0 || i == n) ? 1.0L : (i % 2 == 1 ? 4.0L : 2.0L);
    const long double yaw = start.yaw + static_cast<long double>(cmd.yaw_rate) * (h * i);
    sx += weight * (std::cos(yaw) * cmd.vx - std::sin(yaw) * cmd.vy);
    sy += weight * (std::sin(yaw) * cmd.vx + std::cos(yaw) * cmd.vy);
  }
  return start.position_world +
         Vec3(static_cast<double>(sx * h / 3.0L), static_cast<double>(sy * h / 3.0L), 0.0);
}

std::vector<VelocityCommand> commands() {
  return {{0.5, 0.0, 0.0},  {0.5, 0.0, 1.0},  {0.3, -0.2, -0.8}, {0.0, 0.0, 1.5},
          {-0.4, 0.1, 2.5}, {0.6, 0.1, 1e-7}, {0.6, 0.1, -3e-4}, {0.2, 0.3, 4e-3}};
}

TEST(BodyReference, PositionDerivativeEqualsVelocityWorld) {
  constexpr double h = 1e-5;
  const BodyReferencePoint start = startPose();
  for (const VelocityCommand& cmd : commands()) {
    const double speed = std::hypot(cmd.vx, cmd.vy);
    // Truncation h^2/6 |p'''| = h^2/6 |v| w^2, plus rounding of positions of order 1 m over 2h.
    const double tol = h * h / 6.0 * speed * cmd.yaw_rate * cmd.yaw_rate + 4.0 * 2.2e-16 * 3.0 / (2.0 * h);
    for (int k = 0; k < 100; ++k) {
      const double t = 0.0137 * k + 2.0 * h;
      const BodyReferencePoint p = integrateBodyReference(start, cmd, t);
      const Vec3 fd = (integrateBodyReference(start, cmd, t + h).position_world -
                       integrateBodyReference(start, cmd, t - h).position_world) /
                      (2.0 * h);
      ASSERT_LT((p.velocity_world - fd).cwiseAbs().maxCoeff(), tol) << "w=" << cmd.yaw_rate << " t=" << t;
      const double yaw_fd =
          (integrateBodyReference(start, cmd, t + h).yaw - integrateBodyReference(start, cmd, t - h).yaw) /
          (2.0 * h);
      ASSERT_NEAR(yaw_fd, cmd.yaw_rate, 1e-9);
    }
  }
}

TEST(BodyReference, MatchesQuadratureOfTheVelocity) {
  const BodyReferencePoint start = startPose();
  for (const VelocityCommand& cmd : commands()) {
    for (const double t : {0.0, 0.01, 0.26, 1.0, 3.7}) {
      const BodyReferencePoint p = integrateBodyReference(start, cmd, t);
      const Vec3 ref = quadraturePosition(start, cmd, t);
      ASSERT_LT((p.position_world - ref).cwiseAbs().maxCoeff(), 1e-14) << "w=" << cmd.yaw_rate << " t=" << t;
      EXPECT_EQ(p.position_world.z(), start.position_world.z());
      EXPECT_EQ(p.velocity_world.z(), 0.0);
      EXPECT_DOUBLE_EQ(p.yaw, start.yaw + cmd.yaw_rate * t);
      EXPECT_EQ(p.yaw_rate, cmd.yaw_rate);
      const double c = std::cos(p.yaw), s = std::sin(p.yaw);
      EXPECT_NEAR(p.velocity_world.x(), c * cmd.vx - s * cmd.vy, 1e-15);
      EXPECT_NEAR(p.velocity_world.y(), s * cmd.vx + c * cmd.vy, 1e-15);
    }
  }
}

TEST(BodyReference, ZeroYawRateIsAStraightLine) {
  const BodyReferencePoint start = startPose();
  const VelocityCommand cmd{0.5, -0.2, 0.0};
  const Vec3 v_world(0.5 * std::cos(0.7) + 0.2 * std::sin(0.7), 0.5 * std::sin(0.7) - 0.2 * std::cos(0.7),
                     0.0);
  for (const double t : {0.0, 0.1, 1.0, 10.0}) {
    const BodyReferencePoint p = integrateBodyReference(start, cmd, t);
    EXPECT_LT((p.position_world - (start.position_world + v_world * t)).norm(), 1e-14 * (1.0 + t));
    EXPECT_LT((p.velocity_world - v_world).norm(), 1e-15);
    EXPECT_EQ(p.yaw, start.yaw);
  }
}

TEST(BodyReference, ForwardSpeedWithYawRateDrawsACircleOfRadiusVOverOmega) {
  const BodyReferencePoint start = startPose();
  for (const VelocityCommand& cmd :
       {VelocityCommand{0.5, 0.0, 1.0}, VelocityCommand{0.3, 0.0, -0.6}, VelocityCommand{0.2, -0.15, 2.0}}) {
    const double w = cmd.yaw_rate;
    const double radius = std::hypot(cmd.vx, cmd.vy) / std::abs(w);
    // Centre: from the start, rotate the body velocity by +90 deg and scale by 1/w.
    const double c = std::cos(start.yaw), s = std::sin(start.yaw);
    const Vec3 to_centre_body(-cmd.vy / w, cmd.vx / w, 0.0);
    const Vec3 centre = start.position_world + Vec3(c * to_centre_body.x() - s * to_centre_body.y(),
                                                    s * to_centre_body.x() + c * to_centre_body.y(), 0.0);
    const double period = 2.0 * kPi / std::abs(w);
    for (int k = 0; k <= 64; ++k) {
      const double t = period * k / 64.0;
      const BodyReferencePoint p = integrateBodyReference(start, cmd, t);
      const Vec3 r = p.position_world - centre;
      ASSERT_NEAR(r.head<2>().norm(), radius, 1e-14);
      ASSERT_NEAR(r.head<2>().dot(p.velocity_world.head<2>()), 0.0, 1e-14);  // tangent
    }
    // Half a turn reaches the diametrically opposite point; a full turn comes back.
    const Vec3 opposite = 2.0 * centre - start.position_world;
    EXPECT_LT((integrateBodyReference(start, cmd, 0.5 * period).position_world - opposite).norm(), 1e-14);
    EXPECT_LT((integrateBodyReference(start, cmd, period).position_world - start.position_world).norm(),
              1e-14);
  }
}

TEST(BodyReference, SmoothAcrossTheSmallYawRateLimit) {
  const BodyReferencePoint start = startPose();
  const double t = 0.5;
  // The implementation switches to a series somewhere at small |w t|; scan w across decades and
  // check against the quadrature and for jumps between neighbouring w.
  for (double w_base = 1e-10; w_base < 1.0; w_base *= 1.7) {
    for (const double sign : {1.0, -1.0}) {
      const VelocityCommand cmd{0.6, 0.25, sign * w_base};
      const Vec3 p = integrateBodyReference(start, cmd, t).position_world;
      // A few ulps of coordinates of about 1.2 m.
      ASSERT_LT((p - quadraturePosition(start, cmd, t)).cwiseAbs().maxCoeff(), 2e-15) << cmd.yaw_rate;
    }
  }
  // Neighbouring w on either side of plausible series thresholds |w t| = theta_c: |dp/dw| <= |v| t^2 / 2,
  // so the step of 2e-12 theta_c / t in w may move p by far less than one ulp; any branch jump shows.
  const double speed = std::hypot(0.6, 0.25);
  for (const double theta_c : {1e-8, 1e-6, 1e-4, 1e-3, 1e-2, 1e-1}) {
    for (const double sign : {1.0, -1.0}) {
      const double w = sign * theta_c / t;
      const Vec3 below = integrateBodyReference(start, {0.6, 0.25, w * (1.0 - 1e-12)}, t).position_world;
      const Vec3 above = integrateBodyReference(start, {0.6, 0.25, w * (1.0 + 1e-12)}, t).position_world;
      const double allowed = speed * t * t / 2.0 * 2e-12 * std::abs(w) + 1e-15;
      ASSERT_LT((above - below).norm(), allowed) << "theta_c=" << theta_c;
    }
  }
  // Right at zero, both signs and zero agree.
  const Vec3 zero = integrateBodyReference(start, {0.6, 0.25, 0.0}, t).position_world;
  EXPECT_LT((integrateBodyReference(start, {0.6, 0.25, 1e-300}, t).position_world - zero).norm(), 1e-16);
  EXPECT_LT((integrateBodyReference(start, {0.6, 0.25, -1e-300}, t).position_world - zero).norm(), 1e-16);
}

TEST(BodyReference, ComposesLikeAFlow) {
  // Exact integration of a constant command: going t1 then t2 equals going t1 + t2 at once.
  const BodyReferencePoint start = startPose();
  for (const VelocityCommand& cmd : commands()) {
    const BodyReferencePoint mid = integrateBodyReference(start, cmd, 0.37);
    const BodyReferencePoint two_steps = integrateBodyReference(mid, cmd, 0.81);
    const BodyReferencePoint one_step = integrateBodyReference(start, cmd, 1.18);
    EXPECT_LT((two_steps.position_world - one_step.position_world).norm(), 1e-14);
    EXPECT_NEAR(two_steps.yaw, one_step.yaw, 2e-15);  // a few ulps of yaw ~ 3.6 rad
    EXPECT_LT((two_steps.velocity_world - one_step.velocity_world).norm(), 2e-15);
  }
}

TEST(BodyReference, TrajectoryPointsEqualIntegrateAtMultiplesOfDt) {
  const BodyReferencePoint start = startPose();
  for (const VelocityCommand& cmd : commands()) {
    for (const double dt : {0.01, 0.026}) {
      const std::vector<BodyReferencePoint> traj = bodyReferenceTrajectory(start, cmd, dt, 35);
      ASSERT_EQ(traj.size(), 35u);
      for (int k = 1; k <= 35; ++k) {
        const BodyReferencePoint expected = integrateBodyReference(start, cmd, k * dt);
        const BodyReferencePoint& got = traj[static_cast<std::size_t>(k - 1)];
        ASSERT_EQ(got.position_world, expected.position_world) << k;
        ASSERT_EQ(got.yaw, expected.yaw) << k;
        ASSERT_EQ(got.velocity_world, expected.velocity_world) << k;
        ASSERT_EQ(got.yaw_rate, expected.yaw_rate) << k;
      }
    }
  }
  EXPECT_TRUE(bodyReferenceTrajectory(start, commands()[1], 0.01, 0).empty());
}

TEST(BodyReference, InvalidArgumentsThrow) {
  const BodyReferencePoint start = startPose();
  const VelocityCommand cmd{0.5, 0.0, 0.3};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto message = [](auto f) -> std::string {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no exception";
  };
  EXPECT_THAT(message([&] { bodyReferenceTrajectory(start, cmd, 0.0, 10); }), HasSubstr("dt"));
  EXPECT_THAT(message([&] { bodyReferenceTrajectory(start, cmd, -0.01, 10); }), HasSubstr("dt"));
  EXPECT_THAT(message([&] { bodyReferenceTrajectory(start, cmd, nan, 10); }), HasSubstr("dt"));
  EXPECT_THAT(message([&] { bodyReferenceTrajectory(start, cmd, 0.01, -1); }), HasSubstr("steps"));
  EXPECT_THAT(message([&] { integrateBodyReference(start, cmd, nan); }), HasSubstr("t = nan"));
}

}  // namespace
}  // namespace quietstep::planning
