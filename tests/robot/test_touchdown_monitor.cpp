// Tests of the touchdown monitor against dropped bodies with known answers: a 3 kg sphere
// falling 5 cm (docs/references.md [noise-proxy]: v_n within ~1 % of free fall, m_eff the
// sphere's mass) and the Go1 dropped onto its feet; resting feet give no new events.
#include <gtest/gtest.h>
#include <unistd.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "quietstep/robot/mujoco_robot.h"
#include "quietstep/robot/touchdown_monitor.h"
#include "support/test_paths.h"

namespace quietstep::robot {
namespace {

constexpr double kG = 9.81;
constexpr double kDt = 0.001;
constexpr double kRadius = 0.03, kMass = 3.0, kDrop = 0.05;  // m, kg, m of free fall

// A sphere above a plane, loaded from a scratch file (MuJoCo 2.2.2 loads XML from files only).
class DroppedSphere : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string path = ::testing::TempDir() + "/touchdown_sphere_" + std::to_string(::getpid()) + ".xml";  // ctest runs tests in parallel processes
    std::ofstream(path) << "<mujoco><option timestep=\"0.001\"/><worldbody>"
                           "<geom name=\"floor\" type=\"plane\" size=\"1 1 0.1\"/>"
                           "<body name=\"ball\" pos=\"0 0 " << kRadius + kDrop << "\"><freejoint/>"
                           "<geom name=\"ball\" type=\"sphere\" size=\"" << kRadius << "\" mass=\"" << kMass << "\"/>"
                           "</body></worldbody></mujoco>";
    char error[1000] = "";
    model = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
    ASSERT_NE(model, nullptr) << error;
    data = mj_makeData(model);
    mj_forward(model, data);
    monitor = TouchdownMonitor(model, {mj_name2id(model, mjOBJ_GEOM, "ball")});
  }
  void TearDown() override {
    mj_deleteData(data);
    mj_deleteModel(model);
  }
  void run(double duration) {
    for (long k = 0; k < std::lround(duration / kDt); ++k) {
      mj_step(model, data);
      monitor.update(model, data);
    }
  }
  mjModel* model = nullptr;
  mjData* data = nullptr;
  TouchdownMonitor monitor;
};

// Semi-implicit Euler free fall from rest: v_j = g h j, drop_j = g h² j (j + 1) / 2. The
// contact appears in the first state j whose drop reaches the gap; v_n is that of state j - 1.
double discreteTouchdownSpeed(double gap, int* contact_state) {
  int j = 0;
  while (kG * kDt * kDt * j * (j + 1) / 2.0 < gap) ++j;
  *contact_state = j;
  return kG * kDt * (j - 1);
}

TEST_F(DroppedSphere, OneTouchdownAtTheFreeFallSpeedWithTheSpheresMass) {
  run(0.5);
  ASSERT_EQ(monitor.events().size(), 1u);
  const TouchdownEvent& e = monitor.events()[0];
  int contact_state = 0;
  const double expected = discreteTouchdownSpeed(kDrop, &contact_state);
  EXPECT_NEAR(e.normal_speed_mps, expected, 1e-9);
  EXPECT_NEAR(e.normal_speed_mps, std::sqrt(2.0 * kG * kDrop), 0.015 * std::sqrt(2.0 * kG * kDrop));
  EXPECT_NEAR(e.time_s, contact_state * kDt, 1e-9);
  EXPECT_NEAR(e.tangential_speed_mps, 0.0, 1e-12);
  EXPECT_NEAR(e.normal_world.z(), 1.0, 1e-12) << "points from the floor to the foot";
  // The geom centre is the free body's origin and centre of mass: m_eff is the whole mass.
  EXPECT_NEAR(e.effective_mass_kg, kMass, 1e-9);
  EXPECT_NEAR(e.foot_position_world.z(), kRadius, 0.01);
  // The 20 ms force window: the peak carries the impact, the first step jumps from zero.
  EXPECT_EQ(e.window_steps, 20);
  EXPECT_GT(e.peak_normal_force_n, kMass * kG);
  EXPECT_GT(e.peak_force_rate_nps, e.peak_normal_force_n * 0.5 / 0.02);
  EXPECT_GT(e.mean_square_force_rate, 0.0);
  EXPECT_LE(e.mean_square_force_rate, e.peak_force_rate_nps * e.peak_force_rate_nps);
}

TEST_F(DroppedSphere, ARestingBodyGivesNoNewEvents) {
  run(0.5);
  ASSERT_EQ(monitor.events().size(), 1u);
  run(2.0);
  EXPECT_EQ(monitor.events().size(), 1u);
}

TEST_F(DroppedSphere, TangentialSpeedOfASlidingDrop) {
  data->qvel[0] = 0.3;  // sideways, m/s
  run(0.5);
  ASSERT_GE(monitor.events().size(), 1u);
  EXPECT_NEAR(monitor.events()[0].tangential_speed_mps, 0.3, 1e-9);
  int contact_state = 0;
  EXPECT_NEAR(monitor.events()[0].normal_speed_mps, discreteTouchdownSpeed(kDrop, &contact_state), 1e-9);
}

TEST(TouchdownMonitor, RejectsABadGeom) {
  const std::string path = ::testing::TempDir() + "/touchdown_empty_" + std::to_string(::getpid()) + ".xml";
  std::ofstream(path) << "<mujoco><worldbody><geom type=\"plane\" size=\"1 1 0.1\"/></worldbody></mujoco>";
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  ASSERT_NE(m, nullptr) << error;
  EXPECT_THROW(TouchdownMonitor(m, {5}), std::invalid_argument);
  mj_deleteModel(m);
}

// ---- The Go1 in MujocoRobot ----

LowCommand holdStand() {
  LowCommand c;
  const double stand[3] = {0.0, 0.8, -1.6};
  for (int i = 0; i < kNumJoints; ++i) {
    c.joints[i].q_des = stand[i % 3];
    c.joints[i].qd_des = 0.0;
    c.joints[i].kp = 80.0;
    c.joints[i].kd = 2.0;
  }
  return c;
}

TEST(MujocoRobotTouchdowns, DroppedRobotLandsOnFourFeetAtFreeFallSpeed) {
  MujocoRobot robot(MujocoRobotConfig::ideal(test::flatScene(), "stand"));
  const mjModel* m = robot.mujocoModel();
  mjData* d = robot.mujocoData();
  d->qpos[2] += 0.04;  // lift the trunk: every foot in the air
  mj_forward(m, d);
  double gap[kNumLegs];
  for (Leg leg : kAllLegs) {
    const int geom = mj_name2id(m, mjOBJ_GEOM, (std::string(legName(leg)) + "_foot").c_str());
    gap[legIndex(leg)] = d->geom_xpos[3 * geom + 2] - m->geom_size[3 * geom];
    ASSERT_GT(gap[legIndex(leg)], 0.03) << legName(leg);
  }
  robot.write(holdStand());
  robot.step(0.3);
  ASSERT_EQ(robot.touchdowns().size(), 4u);
  const double total_mass = mj_getTotalmass(m);
  for (const TouchdownEvent& e : robot.touchdowns()) {
    // The held robot falls as one body; one step before contact costs ~1 %.
    const double free_fall = std::sqrt(2.0 * kG * gap[e.leg]);
    EXPECT_NEAR(e.normal_speed_mps, free_fall, 0.015 * free_fall) << legName(legFromIndex(e.leg));
    EXPECT_LT(e.tangential_speed_mps, 0.02);
    // The foot's effective mass: more than nothing, far less than the robot.
    EXPECT_GT(e.effective_mass_kg, 0.05);
    EXPECT_LT(e.effective_mass_kg, 0.5 * total_mass);
    EXPECT_GT(e.peak_normal_force_n, 0.0);
  }
  // Standing on its feet: no new touchdowns.
  robot.step(1.0);
  EXPECT_EQ(robot.touchdowns().size(), 4u);
}

TEST(MujocoRobotTouchdowns, FeetOnTheGroundAtTheStartAreNotTouchdowns) {
  MujocoRobot robot(MujocoRobotConfig::ideal(test::flatScene(), "lying"));
  robot.write(LowCommand::damping(1.0));
  robot.step(1.0);
  EXPECT_TRUE(robot.touchdowns().empty());
}

}  // namespace
}  // namespace quietstep::robot
