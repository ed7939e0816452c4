// buildMpcProblem: trunk references become COM references, foot centres become contact points.
#include <gtest/gtest.h>

#include <cmath>

#include "quietstep/control/mpc_problem_builder.h"
#include "support/footstep_fixtures.h"

namespace quietstep::control {
namespace {

TEST(MpcProblemBuilder, ConvertsTrunkReferencesToTheComAndFeetToContactPoints) {
  planning::FootstepPlanner planner(gait::GaitSchedule::stand(), planning::SwingSettings{}, test::nominalFootholds());
  const auto feet = test::nominalFeet();
  planner.reset(0.0, feet);
  const planning::BodyMotion body = test::movingBody(0.5);
  planner.update(0.0, feet, Vec4::Zero(), body);
  MpcProblemInputs in;
  in.time = 1.0;
  in.horizon = 8;
  in.dt = 0.025;
  in.state.position_world = Vec3(0.1, 0.0, 0.3);
  in.state.orientation = Quat(Eigen::AngleAxisd(0.2, Vec3::UnitZ()));
  in.com_world = in.state.position_world + in.state.rotation() * Vec3(0.01, 0.0, -0.005);
  in.desired_position_world = Vec3(0.1, 0.0, 0.3);
  in.desired_yaw = 0.2;
  in.command.vx = 0.5;
  in.foot_radius = 0.02;
  const mpc::MpcProblem p = buildMpcProblem(in, planner, body);
  ASSERT_EQ(p.reference.size(), 8u);
  ASSERT_EQ(p.contacts.size(), 8u);
  ASSERT_EQ(p.feet_world.size(), 8u);
  EXPECT_EQ(p.x0.com_world, in.com_world);
  // Reference k is at time + (k+1) dt: the trunk moves 0.5 m/s along yaw 0.2; the COM
  // keeps its body-frame offset.
  for (int k = 0; k < 8; ++k) {
    const double t = (k + 1) * in.dt;
    const Mat3 Rk = p.reference[k].rotation;
    const Vec3 trunk = in.desired_position_world + Vec3(std::cos(0.2), std::sin(0.2), 0) * 0.5 * t;
    EXPECT_LT((p.reference[k].com_world - (trunk + Rk * Vec3(0.01, 0.0, -0.005))).norm(), 1e-12);
    EXPECT_LT((p.reference[k].velocity_world - Vec3(std::cos(0.2), std::sin(0.2), 0) * 0.5).norm(), 1e-12);
    for (Leg leg : kAllLegs) {
      EXPECT_TRUE(p.contacts[k][legIndex(leg)]);
      EXPECT_NEAR(p.feet_world[k][legIndex(leg)].z(), 0.0, 1e-12);  // contact point, not the sphere centre
    }
  }
}

}  // namespace
}  // namespace quietstep::control
