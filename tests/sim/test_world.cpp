// The simulated world: the command profile, the handler's leash and generated terrain, each
// against values worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "quietstep/common/config_reader.h"
#include "quietstep/common/paths.h"
#include "quietstep/sim/disturbances.h"
#include "quietstep/sim/terrain.h"

#include <mujoco/mujoco.h>

namespace quietstep::sim {
namespace {

namespace fs = std::filesystem;

TEST(CommandProfile, PiecewiseLinearAndConstantOutside) {
  const std::vector<CommandKeyframe> p = {{0.0, 0.6, 0.0, 0.0}, {10.0, 1.2, 0.0, 1.0}, {20.0, 1.2, 0.2, 1.0}};
  validateCommandProfile(p);
  EXPECT_DOUBLE_EQ(commandAt(p, -1.0).vx, 0.6);
  EXPECT_DOUBLE_EQ(commandAt(p, 5.0).vx, 0.9);
  EXPECT_DOUBLE_EQ(commandAt(p, 5.0).yaw_rate, 0.5);
  EXPECT_DOUBLE_EQ(commandAt(p, 15.0).vy, 0.1);
  EXPECT_DOUBLE_EQ(commandAt(p, 99.0).vy, 0.2);
  EXPECT_THROW(validateCommandProfile({{1.0, 0, 0, 0}, {1.0, 0, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(validateCommandProfile({{0.0, NAN, 0, 0}}), std::invalid_argument);
}

TEST(HandlerLeash, PullsOnlyWhenTautAlongTheLeash) {
  HandlerLeash l;
  l.enabled = true;
  l.stiffness = 100.0;
  l.damping = 0.0;
  l.rest_length = 0.5;
  l.angle = 0.0;  // hand level with the harness, behind it
  l.speed = 1.0;
  const Vec3 start(0, 0, 0.3);
  // The robot keeps pace: the leash stays at its rest length, no force.
  EXPECT_TRUE(leashForce(l, 2.0, start, start + Vec3(2.0, 0, 0), Vec3(1.0, 0, 0)).isZero(1e-12));
  // The robot is 0.1 m ahead of the handler's pace: 10 N backward.
  EXPECT_TRUE(leashForce(l, 2.0, start, start + Vec3(2.1, 0, 0), Vec3(1.0, 0, 0)).isApprox(Vec3(-10, 0, 0), 1e-12));
  // Behind the pace: slack, no push.
  EXPECT_TRUE(leashForce(l, 2.0, start, start + Vec3(1.9, 0, 0), Vec3(1.0, 0, 0)).isZero(1e-12));
  // Damping on the stretch rate, and the handler lets go at max_force.
  l.damping = 20.0;
  EXPECT_TRUE(leashForce(l, 2.0, start, start + Vec3(2.1, 0, 0), Vec3(1.5, 0, 0)).isApprox(Vec3(-20, 0, 0), 1e-12));
  l.max_force = 15.0;
  EXPECT_NEAR(leashForce(l, 2.0, start, start + Vec3(2.1, 0, 0), Vec3(1.5, 0, 0)).norm(), 15.0, 1e-12);
  // Before walking starts there is no pull.
  EXPECT_TRUE(leashForce(l, -0.1, start, start + Vec3(5, 0, 0), Vec3::Zero()).isZero());
  // Out-of-range settings are refused, naming the field.
  HandlerLeash bad = l;
  bad.stiffness = -1.0;
  try {
    validateHandlerLeash(bad);
    ADD_FAILURE() << "accepted a negative stiffness";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("stiffness"), std::string::npos);
  }
  bad = l;
  bad.rest_length = 0.0;
  EXPECT_THROW(validateHandlerLeash(bad), std::invalid_argument);
}

// ---- Generated terrain ----

struct LoadedModel {
  mjModel* m = nullptr;
  explicit LoadedModel(const std::string& path) {
    char error[1000] = "";
    m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
    if (m == nullptr) ADD_FAILURE() << error;
  }
  ~LoadedModel() { mj_deleteModel(m); }
};

TEST(Terrain, EachTypeLoadsWithTheRobotAndItsKeyframes) {
  const fs::path dir = fs::temp_directory_path();
  for (const std::string type : {"blocks", "boxes", "slippery"}) {
    TerrainSpec spec;
    spec.type = type;
    spec.count = 7;
    const std::string path =
        writeTerrainScene(spec, (dir / ("qs_terrain_" + type + "_" + std::to_string(::getpid()) + ".xml")).string());
    LoadedModel model(path);
    ASSERT_NE(model.m, nullptr) << type;
    const int free_boxes = type == "boxes" ? 7 : 0;
    EXPECT_EQ(model.m->nq, 19 + 7 * free_boxes) << type;  // the robot's 19 + a free joint per box
    EXPECT_GE(mj_name2id(model.m, mjOBJ_KEY, "lying"), 0) << type;
    EXPECT_GE(mj_name2id(model.m, mjOBJ_BODY, "trunk"), 0) << type;
    if (type == "blocks") {
      EXPECT_GE(mj_name2id(model.m, mjOBJ_GEOM, "block6"), 0);
    }
    if (type == "slippery") {
      const int g = mj_name2id(model.m, mjOBJ_GEOM, "slippery");
      ASSERT_GE(g, 0);
      EXPECT_EQ(model.m->geom_friction[3 * g], spec.friction);
      EXPECT_EQ(model.m->geom_priority[g], 2) << "must outrank the feet's priority 1";
    }
    fs::remove(path);
  }
}

TEST(Terrain, TheSeedDecidesTheLayout) {
  const fs::path dir = fs::temp_directory_path();
  auto text = [&](unsigned seed, const std::string& name) {
    TerrainSpec spec;
    spec.type = "blocks";
    spec.seed = seed;
    const std::string path = writeTerrainScene(spec, (dir / name).string());
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    fs::remove(path);
    return ss.str();
  };
  EXPECT_EQ(text(4, "qs_a.xml"), text(4, "qs_b.xml"));
  EXPECT_NE(text(4, "qs_a.xml"), text(5, "qs_b.xml"));
}

// The course's surface, found by casting rays straight down in MuJoCo, is where the geometry says:
// treads at k * rise, the landing at steps * rise, the ramp falling at its slope, the floor after it.
TEST(Terrain, StairCourseSurfaceMatchesItsGeometry) {
  TerrainSpec spec;
  spec.type = "course";
  const fs::path dir = fs::temp_directory_path();
  const std::string path =
      writeTerrainScene(spec, (dir / ("qs_course_" + std::to_string(::getpid()) + ".xml")).string());
  LoadedModel model(path);
  ASSERT_NE(model.m, nullptr);
  mjData* d = mj_makeData(model.m);
  mj_forward(model.m, d);
  const StairGeometry g = stairGeometry(spec);
  auto surface = [&](double x) {
    const mjtNum from[3] = {x, 0.3, 2.0}, down[3] = {0, 0, -1};
    const mjtByte groups[6] = {1, 0, 1, 1, 1, 1};  // not the robot's group 1
    int geom = -1;
    return 2.0 - mj_ray(model.m, d, from, down, groups, 1, -1, &geom);
  };
  // The scene file prints 6 significant digits (a few micrometres on the ramp's centre and angle).
  constexpr double kTextPrecision = 1e-5;
  const double top = g.steps * g.rise, ramp_start = g.start + (g.steps - 1) * g.tread + g.landing;
  EXPECT_NEAR(surface(g.start - 0.1), 0.0, kTextPrecision);
  for (int k = 0; k + 1 < g.steps; ++k)
    EXPECT_NEAR(surface(g.start + (k + 0.5) * g.tread), (k + 1) * g.rise, kTextPrecision);
  EXPECT_NEAR(surface(ramp_start - 0.1), top, kTextPrecision);
  EXPECT_NEAR(surface(ramp_start + 0.5), top - 0.5 * std::tan(g.ramp_slope), kTextPrecision);
  EXPECT_NEAR(surface(ramp_start + top / std::tan(g.ramp_slope) + 0.3), 0.0, kTextPrecision);
  mj_deleteData(d);
  fs::remove(path);
  // Jitter stays within its documented bounds and follows the seed.
  spec.jitter = true;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    spec.seed = seed;
    const StairGeometry j = stairGeometry(spec);
    EXPECT_LE(std::abs(j.rise - spec.rise), 0.01 + 1e-12);
    EXPECT_LE(std::abs(j.tread - spec.tread), 0.05 + 1e-12);
    EXPECT_LE(std::abs(j.start - spec.start), 0.1 + 1e-12);
    EXPECT_LE(std::abs(j.lateral), 0.05 + 1e-12);
    EXPECT_LE(std::abs(j.yaw), 3.0 * M_PI / 180 + 1e-12);
  }
  spec.seed = 3;
  EXPECT_EQ(stairGeometry(spec).rise, stairGeometry(spec).rise);
  spec.rise = 0.5;
  EXPECT_THROW(validateTerrain(spec), std::invalid_argument);
}

TEST(Terrain, BadSpecsAreNamed) {
  TerrainSpec spec;
  spec.type = "lava";
  EXPECT_THROW(validateTerrain(spec), std::invalid_argument);
  spec.type = "blocks";
  spec.max_height = 0.5;
  try {
    validateTerrain(spec);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_height"), std::string::npos);
  }
}

}  // namespace
}  // namespace quietstep::sim
