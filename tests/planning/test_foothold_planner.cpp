// Foothold heuristic: hand-computed cases, a scalar re-derivation of the header formula, the
// kinematic clamp and left/right mirror symmetry; the external-force offset against the static
// moment balance it stands for.
#include "quietstep/planning/foothold_planner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace quietstep::planning {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTol = 1e-14;

// Left/right and front/rear symmetric feet; the z of -0.3 must be ignored by the planner.
std::array<Vec3, kNumLegs> nominalFeet() {
  std::array<Vec3, kNumLegs> feet;
  for (Leg leg : kAllLegs) feet[legIndex(leg)] = Vec3(frontSign(leg) * 0.19, leftSign(leg) * 0.13, -0.3);
  return feet;
}

FootholdPlanner planner(FootholdSettings params = {}) { return FootholdPlanner(nominalFeet(), params); }

// The header formula written out per component with scalar trigonometry, no Eigen rotations.
Vec3 referenceFoothold(Leg leg, const FootholdInput& in, double t_td, const FootholdSettings& p) {
  const Vec3 hip = nominalFeet()[legIndex(leg)];
  const double c = std::cos(in.yaw), s = std::sin(in.yaw);
  const double vcx = c * in.velocity_cmd_body.x() - s * in.velocity_cmd_body.y();
  const double vcy = s * in.velocity_cmd_body.x() + c * in.velocity_cmd_body.y();
  const double ct = std::cos(in.yaw + in.yaw_rate_cmd * t_td), st = std::sin(in.yaw + in.yaw_rate_cmd * t_td);
  const double hip_x = in.position_world.x() + vcx * t_td + ct * hip.x() - st * hip.y();
  const double hip_y = in.position_world.y() + vcy * t_td + st * hip.x() + ct * hip.y();
  const double k = p.capture_gain_scale * std::sqrt(in.com_height / p.gravity);
  const double kc = in.com_height / (2.0 * p.gravity);
  const double vx = in.velocity_world.x(), vy = in.velocity_world.y(), w = in.yaw_rate_cmd;
  // v x (0, 0, w) = (vy w, -vx w, 0).
  const double ox = vcx * in.stance_time / 2.0 + k * (vx - vcx) + kc * vy * w;
  const double oy = vcy * in.stance_time / 2.0 + k * (vy - vcy) - kc * vx * w;
  return Vec3(hip_x + std::clamp(ox, -p.max_offset, p.max_offset),
              hip_y + std::clamp(oy, -p.max_offset, p.max_offset), in.ground_height);
}

void expectVecNear(const Vec3& actual, const Vec3& expected, double tol) {
  EXPECT_LT((actual - expected).cwiseAbs().maxCoeff(), tol)
      << "actual " << actual.transpose() << "\nexpected " << expected.transpose();
}

TEST(FootholdPlanner, StandingStillPutsTheFootUnderTheHip) {
  FootholdInput in;
  in.position_world = Vec3(1.0, 2.0, 0.3);
  in.ground_height = 0.02;
  const FootholdPlanner fp = planner();
  expectVecNear(fp.plan(Leg::FR, in, 0.1), Vec3(1.19, 1.87, 0.02), kTol);
  expectVecNear(fp.plan(Leg::RL, in, 0.0), Vec3(0.81, 2.13, 0.02), kTol);
  // Facing +y: the body x axis is world +y, the body y axis world -x.
  in.yaw = kPi / 2.0;
  expectVecNear(fp.plan(Leg::FR, in, 0.1), Vec3(1.13, 2.19, 0.02), kTol);
  expectVecNear(fp.plan(Leg::RL, in, 0.1), Vec3(0.87, 1.81, 0.02), kTol);
}

TEST(FootholdPlanner, PureForwardCommandAddsHalfTheStanceStride) {
  FootholdInput in;
  in.velocity_cmd_body = Vec3(0.5, 0.0, 0.0);
  in.velocity_world = Vec3(0.5, 0.0, 0.0);  // tracking the command: no capture term
  in.stance_time = 0.3;
  const FootholdPlanner fp = planner();
  // x = v t_td + hip_x + v T_st / 2 = 0.05 + 0.19 + 0.075.
  expectVecNear(fp.plan(Leg::FR, in, 0.1), Vec3(0.315, -0.13, 0.0), kTol);
  expectVecNear(fp.plan(Leg::RR, in, 0.1), Vec3(-0.065, -0.13, 0.0), kTol);
  // Heading +y: the same step, rotated.
  in.yaw = kPi / 2.0;
  in.velocity_world = Vec3(0.0, 0.5, 0.0);
  expectVecNear(fp.plan(Leg::FR, in, 0.1), Vec3(0.13, 0.315, 0.0), kTol);
}

TEST(FootholdPlanner, VelocityErrorAddsCaptureTermWithGainSqrtHOverG) {
  FootholdInput in;
  in.velocity_world = Vec3(0.2, -0.1, 0.7);  // z must not matter
  in.com_height = 0.3;
  const double gain = std::sqrt(0.3 / 9.81);  // ~0.1749 s, the LIP time constant
  const Vec3 hip(0.19, 0.13, 0.0);
  for (const double scale : {0.0, 1.0, 2.0}) {
    FootholdSettings params;
    params.capture_gain_scale = scale;
    const Vec3 foot = planner(params).plan(Leg::FL, in, 0.05);
    expectVecNear(foot, hip + scale * gain * Vec3(0.2, -0.1, 0.0), kTol);
  }
  // The error is relative to the commanded world velocity (command (0.3, 0) body at yaw pi/2).
  in.yaw = kPi / 2.0;
  in.velocity_cmd_body = Vec3(0.3, 0.0, 0.0);
  in.velocity_world = Vec3(0.1, 0.3, 0.0);
  in.stance_time = 0.0;  // isolate the capture term
  const Vec3 hip_yawed(-0.13, 0.19, 0.0);
  expectVecNear(planner().plan(Leg::FL, in, 0.0), hip_yawed + gain * Vec3(0.1, 0.0, 0.0), kTol);
}

TEST(FootholdPlanner, YawedLateralCommand) {
  FootholdInput in;
  in.yaw = 0.3;
  in.velocity_cmd_body = Vec3(0.0, 0.3, 0.0);
  in.velocity_world = Vec3(-0.3 * std::sin(0.3), 0.3 * std::cos(0.3), 0.0);
  in.stance_time = 0.2;
  const double t_td = 0.08;
  // Body +y at yaw 0.3 is world (-sin 0.3, cos 0.3); the hip and the stride rotate with it.
  const Vec3 dir(-std::sin(0.3), std::cos(0.3), 0.0);
  const Vec3 hip_world(0.19 * std::cos(0.3) + 0.13 * std::sin(0.3),
                       0.19 * std::sin(0.3) - 0.13 * std::cos(0.3), 0);
  const Vec3 expected = hip_world + 0.3 * dir * (t_td + 0.5 * 0.2);
  expectVecNear(planner().plan(Leg::FR, in, t_td), expected, kTol);
}

TEST(FootholdPlanner, TurningRotatesTheHipAndAddsTheCentrifugalTerm) {
  FootholdInput in;
  in.velocity_cmd_body = Vec3(0.4, 0.0, 0.0);
  in.velocity_world = Vec3(0.4, 0.0, 0.0);
  in.yaw_rate_cmd = 1.0;  // turning left
  in.com_height = 0.3;
  in.stance_time = 0.3;
  const double t_td = 0.1;
  // Hip rotated by yaw_rate * t_td = 0.1 rad.
  const Vec3 hip(0.19 * std::cos(0.1) + 0.13 * std::sin(0.1), 0.19 * std::sin(0.1) - 0.13 * std::cos(0.1), 0);
  // (h / 2g) (v x w) = (0.3 / 19.62) * (0, -0.4, 0): the foot goes to the outside of the turn.
  const Vec3 centrifugal(0.0, -0.4 * 0.3 / 19.62, 0.0);
  const Vec3 expected = hip + Vec3(0.04, 0.0, 0.0) + Vec3(0.06, 0.0, 0.0) + centrifugal;
  expectVecNear(planner().plan(Leg::FR, in, t_td), expected, kTol);
}

TEST(FootholdPlanner, ClampEngagesPerAxisAroundTheHip) {
  FootholdInput in;
  in.velocity_world = Vec3(3.0, -3.0, 0.0);  // capture ~(0.52, -0.52): both axes clamp
  const FootholdPlanner fp = planner();
  expectVecNear(fp.plan(Leg::FR, in, 0.0), Vec3(0.19 + 0.25, -0.13 - 0.25, 0.0), kTol);
  // Only x clamps; y keeps its unclamped value.
  in.velocity_world = Vec3(2.0, 0.5, 0.0);
  const double gain = std::sqrt(0.30 / 9.81);
  expectVecNear(fp.plan(Leg::FR, in, 0.0), Vec3(0.19 + 0.25, -0.13 + 0.5 * gain, 0.0), kTol);
  // A tighter box, with a yaw and a moving body: the offset is measured from hip_td in the world frame.
  FootholdSettings tight;
  tight.max_offset = 0.1;
  in.yaw = 1.1;
  in.position_world = Vec3(0.5, -0.4, 0.3);
  in.velocity_cmd_body = Vec3(0.2, 0.0, 0.0);
  in.velocity_world = Vec3(-2.0, 4.0, 0.0);
  const Vec3 hip_td =
      in.position_world + 0.1 * Vec3(0.2 * std::cos(1.1), 0.2 * std::sin(1.1), 0.0) +
      Vec3(0.19 * std::cos(1.1) + 0.13 * std::sin(1.1), 0.19 * std::sin(1.1) - 0.13 * std::cos(1.1), 0);
  const Vec3 foot = planner(tight).plan(Leg::FR, in, 0.1);
  EXPECT_NEAR(foot.x() - hip_td.x(), -0.1, kTol);
  EXPECT_NEAR(foot.y() - hip_td.y(), 0.1, kTol);
}

// Mirror image through the world x-z plane (y -> -y): yaw and yaw rate change sign, and the
// body-frame command's vy changes sign. Left and right legs swap.
FootholdInput mirrored(const FootholdInput& in) {
  const Vec3 m(1.0, -1.0, 1.0);
  FootholdInput out = in;
  out.position_world = in.position_world.cwiseProduct(m);
  out.velocity_world = in.velocity_world.cwiseProduct(m);
  out.velocity_cmd_body = in.velocity_cmd_body.cwiseProduct(m);
  out.yaw = -in.yaw;
  out.yaw_rate_cmd = -in.yaw_rate_cmd;
  return out;
}

Leg mirrorLeg(Leg leg) {
  switch (leg) {
    case Leg::FR: return Leg::FL;
    case Leg::FL: return Leg::FR;
    case Leg::RR: return Leg::RL;
    case Leg::RL: return Leg::RR;
  }
  return leg;
}

TEST(FootholdPlanner, LeftRightMirrorSymmetry) {
  FootholdInput in;
  in.position_world = Vec3(0.7, 0.4, 0.31);
  in.yaw = 0.35;
  in.velocity_world = Vec3(0.45, 0.12, 0.0);
  in.velocity_cmd_body = Vec3(0.5, 0.1, 0.0);
  in.yaw_rate_cmd = 0.6;
  in.stance_time = 0.25;
  const FootholdPlanner fp = planner();
  const Vec3 m(1.0, -1.0, 1.0);
  for (Leg leg : kAllLegs) {
    const Vec3 original = fp.plan(leg, in, 0.07);
    const Vec3 mirror = fp.plan(mirrorLeg(leg), mirrored(in), 0.07);
    expectVecNear(mirror, original.cwiseProduct(m), kTol);
  }
  // Standing still at yaw 0, the feet themselves are mirror pairs.
  const FootholdInput still;
  expectVecNear(fp.plan(Leg::FL, still, 0.0), fp.plan(Leg::FR, still, 0.0).cwiseProduct(m), kTol);
}

TEST(FootholdPlanner, GeneralCasesMatchScalarReference) {
  FootholdSettings params;
  params.gravity = 9.79;
  params.capture_gain_scale = 0.8;
  params.max_offset = 0.18;
  const FootholdPlanner fp = planner(params);
  for (int k = 0; k < 50; ++k) {
    FootholdInput in;
    in.position_world = Vec3(0.1 * k, -0.03 * k, 0.28);
    in.yaw = -3.0 + 0.13 * k;
    in.velocity_world = Vec3(0.6 * std::sin(0.7 * k), 0.4 * std::cos(1.3 * k), 0.05);
    in.velocity_cmd_body = Vec3(0.5 * std::cos(0.4 * k), 0.2 * std::sin(0.9 * k), 0.3);
    in.yaw_rate_cmd = 1.2 * std::sin(0.5 * k);
    in.com_height = 0.26 + 0.002 * k;
    in.ground_height = -0.01 * k;
    in.stance_time = 0.2 + 0.004 * k;
    const double t_td = 0.003 * k;
    for (Leg leg : kAllLegs) {
      expectVecNear(fp.plan(leg, in, t_td), referenceFoothold(leg, in, t_td, params), 1e-13);
    }
  }
}

TEST(FootholdPlanner, VerticalComponentsAreIgnored) {
  FootholdInput in;
  in.yaw = 0.2;
  in.velocity_cmd_body = Vec3(0.3, 0.05, 0.0);
  in.velocity_world = Vec3(0.25, 0.02, 0.0);
  in.yaw_rate_cmd = 0.4;
  in.ground_height = 0.05;
  const FootholdPlanner fp = planner();
  std::array<Vec3, kNumLegs> feet_other_z = nominalFeet();
  for (Vec3& f : feet_other_z) f.z() = 0.7;
  const FootholdPlanner other(feet_other_z, FootholdSettings{});
  FootholdInput in_z = in;
  in_z.position_world.z() = 1.5;
  in_z.velocity_world.z() = -2.0;
  in_z.velocity_cmd_body.z() = 3.0;
  for (Leg leg : kAllLegs) {
    const Vec3 a = fp.plan(leg, in, 0.1);
    EXPECT_EQ(a, other.plan(leg, in_z, 0.1));
    EXPECT_EQ(a.z(), 0.05);
  }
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

TEST(FootholdPlanner, InvalidArgumentsThrow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expectInvalid([] { planner(FootholdSettings{0.0, 1.0, 0.25}); }, "gravity");
  expectInvalid([] { planner(FootholdSettings{9.81, -0.5, 0.25}); }, "capture_gain_scale");
  expectInvalid([] { planner(FootholdSettings{9.81, 1.0, 0.0}); }, "max_offset");
  expectInvalid([&] { planner(FootholdSettings{9.81, 1.0, nan}); }, "max_offset");
  std::array<Vec3, kNumLegs> bad = nominalFeet();
  bad[legIndex(Leg::RR)].y() = nan;
  expectInvalid([&] { FootholdPlanner(bad, FootholdSettings{}); }, "nominal_foot_body[RR].y");
  bad[legIndex(Leg::RR)].y() = -0.13;
  bad[legIndex(Leg::RR)].z() = nan;  // z is never used
  EXPECT_NO_THROW(FootholdPlanner(bad, FootholdSettings{}));

  const FootholdPlanner fp = planner();
  FootholdInput in;
  expectInvalid([&] { fp.plan(Leg::FR, in, -0.01); }, "time_to_touchdown");
  expectInvalid([&] { fp.plan(Leg::FR, in, nan); }, "time_to_touchdown");
  in.com_height = 0.0;
  expectInvalid([&] { fp.plan(Leg::FR, in, 0.1); }, "com_height");
  in.com_height = 0.3;
  in.stance_time = -0.1;
  expectInvalid([&] { fp.plan(Leg::FR, in, 0.1); }, "stance_time");
  in.stance_time = 0.25;
  in.weight = -1.0;
  expectInvalid([&] { fp.plan(Leg::FR, in, 0.1); }, "weight");
  in.weight = 120.0;
  in.external_force_world = Vec3(0.0, nan, 0.0);
  expectInvalid([&] { fp.plan(Leg::FR, in, 0.1); }, "external_force_world[1]");
  FootholdSettings bad_gain;
  bad_gain.external_force_gain = -0.1;
  expectInvalid([&] { planner(bad_gain); }, "external_force_gain");
  FootholdSettings bad_band;
  bad_band.external_force_dead_band = nan;
  expectInvalid([&] { planner(bad_band); }, "external_force_dead_band");
  expectInvalid([] { externalForceOffset(Vec3::Zero(), 120.0, 0.3, 0.0); }, "max_offset");
}

// ---- External force ----

// The moment about the COM of the feet's total force (weight support less the external force,
// the external force acting at the COM) applied at the centre of pressure: the ground point h below
// the COM moved by `offset`.
Vec3 momentAboutCom(const Vec3& offset, const Vec3& external_force, double weight, double h) {
  const Vec3 feet_force = Vec3(0.0, 0.0, weight) - external_force;
  const Vec3 lever = Vec3(offset.x(), offset.y(), -h);
  return lever.cross(feet_force);
}

TEST(FootholdExternalForce, TheOffsetHoldsTheForceWithoutAMomentOnTheTrunk) {
  const double weight = 12.8 * 9.81, h = 0.29;
  const std::array<Vec3, 5> forces = {Vec3(-17.68, 0.0, 17.68), Vec3(0.0, 12.0, 0.0), Vec3(8.0, -5.0, -10.0),
                                      Vec3(-3.0, 4.0, 30.0), Vec3(0.0, 0.0, 20.0)};
  for (const Vec3& f : forces) {
    const Vec3 offset = externalForceOffset(f, weight, h, 1.0);
    EXPECT_EQ(offset.z(), 0.0);
    const Vec3 moment = momentAboutCom(offset, f, weight, h);
    EXPECT_NEAR(moment.x(), 0.0, 1e-12) << f.transpose();
    EXPECT_NEAR(moment.y(), 0.0, 1e-12) << f.transpose();
    // Without the offset the same force leaves a moment of |h f_xy|.
    EXPECT_NEAR(momentAboutCom(Vec3::Zero(), f, weight, h).head<2>().norm(), h * f.head<2>().norm(), 1e-12);
  }
}

TEST(FootholdExternalForce, TheHandlersDragMovesTheFeetBack) {
  // 25 N backward and upward at 45 deg on a 12.8 kg robot, COM 0.29 m up: 0.29 * 17.68 / (125.57 - 17.68).
  const double f = 25.0 / std::sqrt(2.0), weight = 12.8 * 9.81;
  const Vec3 offset = externalForceOffset(Vec3(-f, 0.0, f), weight, 0.29, 0.1);
  EXPECT_NEAR(offset.x(), -0.29 * f / (weight - f), 1e-15);
  EXPECT_NEAR(offset.x(), -0.0475, 5e-4);
  EXPECT_EQ(offset.y(), 0.0);
}

TEST(FootholdExternalForce, ClampsAndLimits) {
  const double weight = 100.0;
  // Per-axis clamp.
  expectVecNear(externalForceOffset(Vec3(-200.0, 50.0, 0.0), weight, 0.3, 0.1), Vec3(-0.1, 0.1, 0.0), kTol);
  // A force lifting more than half the weight: the feet are taken to carry half of it.
  expectVecNear(externalForceOffset(Vec3(10.0, 0.0, 80.0), weight, 0.3, 1.0), Vec3(0.3 * 10.0 / 50.0, 0.0, 0.0),
                kTol);
  // No weight given: no offset.
  EXPECT_EQ(externalForceOffset(Vec3(10.0, 10.0, 0.0), 0.0, 0.3, 1.0), Vec3::Zero());
}

// The planner adds gain x the offset of the force shortened by the dead band, inside the kinematic box.
TEST(FootholdExternalForce, ThePlannerAddsTheDeadBandedOffset) {
  FootholdInput in;
  in.position_world = Vec3(0.3, -0.2, 0.3);
  in.yaw = 0.4;
  in.velocity_cmd_body = Vec3(0.8, 0.0, 0.0);
  in.velocity_world = Vec3(0.7, 0.1, 0.0);
  in.com_height = 0.29;
  in.stance_time = 0.3;
  in.weight = 125.0;
  FootholdSettings off;
  FootholdSettings on;
  on.external_force_gain = 0.8;
  on.external_force_dead_band = 5.0;
  on.max_external_offset = 0.2;
  const Vec3 force(-12.0, 9.0, 4.0);  // |f_xy| = 15 N: 10 N beyond the dead band
  in.external_force_world = force;
  const Vec3 shortened(-12.0 * 10.0 / 15.0, 9.0 * 10.0 / 15.0, 4.0);
  const Vec3 expected_offset = 0.8 * externalForceOffset(shortened, 125.0, 0.29, 0.2);
  for (Leg leg : kAllLegs) {
    FootholdInput without = in;
    without.external_force_world = Vec3::Zero();
    const Vec3 base = planner(off).plan(leg, without, 0.05);
    // Gain 0 ignores the force.
    expectVecNear(planner(off).plan(leg, in, 0.05), base, kTol);
    expectVecNear(planner(on).plan(leg, in, 0.05), base + expected_offset, kTol);
    // Inside the dead band nothing moves.
    FootholdInput weak = in;
    weak.external_force_world = Vec3(3.0, -3.0, 10.0);
    expectVecNear(planner(on).plan(leg, weak, 0.05), base, kTol);
  }
}

}  // namespace
}  // namespace quietstep::planning
