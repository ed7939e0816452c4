// Scenario files, the command profile, the handler's leash and sweep expansion and running,
// each against values worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "quietstep/common/config_reader.h"
#include "quietstep/common/paths.h"
#include "quietstep/sim/disturbances.h"
#include "quietstep/sim/scenario.h"
#include "quietstep/sim/sweep.h"
#include "quietstep/sim/terrain.h"

#include <mujoco/mujoco.h>

namespace quietstep::sim {
namespace {

namespace fs = std::filesystem;

std::string configErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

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

TEST(Scenario, ReadsEveryPart) {
  const YAML::Node node = YAML::Load(R"(
name: test
controller: cmpc-fast
profile: config/quiet.yaml
controller_overrides: {gait: {swing_time: 0.2}}
duration: 7
command: [{t: 0, vx: 0.5}, {t: 4, vx: 1.0, yaw_rate: 0.5}]
disturbances:
  drag: {force: 25, angle_deg: 30}
  leash: {stiffness: 150, speed: 0.9}
  pushes: [{force: [0, 80, 0], start: 3, duration: 0.02}]
  random_pushes: {count: 2, min_force: 40, max_force: 60, start: 1, end: 5, seed: 3}
mismatch: {payload_mass: 1.5, foot_friction: 0.3}
sensors: {ideal: true, seed: 9, estimator: ground-truth}
sensor_faults: [{kind: frozen-imu, start: 2, duration: 0.5}]
failure: {max_tilt: 0.8}
)");
  const RunOptions o = scenarioFromYaml(node, "inline");
  EXPECT_EQ(o.scenario_name, "test");
  EXPECT_EQ(o.controller, "cmpc-fast");
  EXPECT_NE(o.config_overrides.find("swing_time: 0.2"), std::string::npos) << o.config_overrides;
  EXPECT_EQ(o.duration, 7.0);
  ASSERT_EQ(o.command_profile.size(), 2u);
  EXPECT_EQ(o.command_profile[1].yaw_rate, 0.5);
  EXPECT_EQ(o.drag_force, 25.0);
  EXPECT_NEAR(o.drag_angle, M_PI / 6, 1e-12);
  EXPECT_TRUE(o.leash.enabled);
  EXPECT_EQ(o.leash.stiffness, 150.0);
  ASSERT_EQ(o.walk_pushes.size(), 3u);
  EXPECT_EQ(o.walk_pushes[2].force_world, Vec3(0, 80, 0));  // the listed push comes after the random ones
  for (int i = 0; i < 2; ++i) {
    EXPECT_GE(o.walk_pushes[i].force_world.norm(), 40.0 - 1e-9);
    EXPECT_LE(o.walk_pushes[i].force_world.norm(), 60.0 + 1e-9);
    EXPECT_EQ(o.walk_pushes[i].force_world.z(), 0.0);
  }
  EXPECT_EQ(o.mismatch.payload_mass, 1.5);
  EXPECT_TRUE(o.ideal_sensors);
  EXPECT_EQ(o.seed, 9u);
  EXPECT_EQ(o.estimator, "ground-truth");
  ASSERT_EQ(o.sensor_faults.size(), 1u);
  EXPECT_EQ(o.fall_tilt, 0.8);
  // Random pushes are reproducible from their seed.
  EXPECT_EQ(scenarioFromYaml(node, "again").walk_pushes[0].force_world, o.walk_pushes[0].force_world);
}

TEST(Scenario, ErrorsNameTheKey) {
  EXPECT_NE(configErrorOf([] { scenarioFromYaml(YAML::Load("speed: 1"), "f.yaml"); }).find("'speed'"), std::string::npos);
  EXPECT_NE(configErrorOf([] { scenarioFromYaml(YAML::Load("controller: mpc9"), "f.yaml"); }).find("controller"),
            std::string::npos);
  const std::string range = configErrorOf([] { scenarioFromYaml(YAML::Load("command: {vx: 9}"), "f.yaml"); });
  EXPECT_NE(range.find("command.vx"), std::string::npos) << range;
  EXPECT_NE(range.find("f.yaml"), std::string::npos) << range;
  EXPECT_NE(configErrorOf([] { scenarioFromYaml(YAML::Load("disturbances: {drag: {force: 25, angel: 3}}"), "f"); })
                .find("disturbances.drag.angel"),
            std::string::npos);
  EXPECT_NE(configErrorOf([] { scenarioFromYaml(YAML::Load("sensor_faults: [{kind: gremlin}]"), "f"); }).find("kind"),
            std::string::npos);
  EXPECT_NE(configErrorOf([] { scenarioFromYaml(YAML::Load("command: [{t: 1}, {t: 0}]"), "f"); }).find("increase"),
            std::string::npos);
  // Operator cues, the camera, the stair terrain.
  EXPECT_NE(configErrorOf([] { scenarioFromYaml(YAML::Load("operator: [{t: 1, command: jump}]"), "f"); })
                .find("operator[0].command"),
            std::string::npos);
  EXPECT_NE(configErrorOf([] {
              scenarioFromYaml(YAML::Load("operator: [{t: 5, command: go}, {t: 2, command: stop}]"), "f");
            }).find("operator[1].t"),
            std::string::npos);
  EXPECT_NE(configErrorOf([] { scenarioFromYaml(YAML::Load("operator: {t: 1}"), "f"); }).find("operator must be a list"),
            std::string::npos);
  EXPECT_NE(configErrorOf([] { scenarioFromYaml(YAML::Load("camera: {enabled: true, fps: 30}"), "f"); })
                .find("camera.fps"),
            std::string::npos);
  EXPECT_NE(configErrorOf([] { scenarioFromYaml(YAML::Load("terrain: {type: stairs, rise: 0.5}"), "f"); })
                .find("terrain.rise"),
            std::string::npos);
  const RunOptions o = scenarioFromYaml(
      YAML::Load("camera: {enabled: true, rate: 15}\noperator: [{t: 8, command: go}]\n"
                 "terrain: {type: course, rise: 0.12, tread: 0.5, jitter: true}"),
      "f");
  EXPECT_TRUE(o.camera);
  EXPECT_DOUBLE_EQ(o.camera_config.rate, 15.0);
  ASSERT_EQ(o.operator_events.size(), 1u);
  EXPECT_EQ(o.operator_events[0].command, "go");
  EXPECT_DOUBLE_EQ(o.operator_events[0].time, 8.0);
  EXPECT_EQ(o.terrain.type, "course");
  EXPECT_DOUBLE_EQ(o.terrain.rise, 0.12);
  EXPECT_TRUE(o.terrain.jitter);
}

TEST(Scenario, ShippedScenarioFilesLoad) {
  for (const auto& entry : fs::directory_iterator(projectPath("config/scenarios")))
    EXPECT_NO_THROW(loadScenario(entry.path().string())) << entry.path();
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
    const std::string path = writeTerrainScene(spec, (dir / ("qs_terrain_" + type + "_" + std::to_string(::getpid()) + ".xml")).string());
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
  const std::string path = writeTerrainScene(spec, (dir / ("qs_course_" + std::to_string(::getpid()) + ".xml")).string());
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
  for (int k = 0; k + 1 < g.steps; ++k) EXPECT_NEAR(surface(g.start + (k + 0.5) * g.tread), (k + 1) * g.rise, kTextPrecision);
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

// ---- Sweeps ----

class SweepTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("quietstep_sweep_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "base.yaml") << "name: base\nduration: 1\ncommand: {vx: 0.5}\n";
    std::ofstream(dir_ / "sweep.yaml") << "name: t\nbase: " << (dir_ / "base.yaml").string() << "\nout: "
                                       << (dir_ / "out").string()
                                       << "\nmatrix:\n  controller: [cmpc-fast, nmpc]\n"
                                          "  speed:\n    - {label: slow, command.vx: 0.6}\n"
                                          "    - {label: fast, command.vx: 1.2, duration: 2}\n";
    // A stand-in for the quietstep binary: writes a summary.json quoting its scenario.
    const fs::path fake = dir_ / "fake_quietstep.sh";
    std::ofstream(fake) << "#!/bin/sh\n# run --scenario FILE --out DIR\n"
                           "vx=$(grep -o 'vx: [0-9.]*' \"$3\" | cut -d' ' -f2)\n"
                           "echo \"{\\\"fell\\\": false, \\\"vx\\\": $vx}\" > \"$5/summary.json\"\n";
    fs::permissions(fake, fs::perms::owner_all);
    fake_ = fake.string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string fake_;
};

TEST_F(SweepTest, ExpandsTheCrossProductWithLabelsAndDottedKeys) {
  const Sweep s = loadSweep((dir_ / "sweep.yaml").string());
  ASSERT_EQ(s.runs.size(), 4u);
  EXPECT_EQ(s.runs[0].folder, "controller=cmpc-fast,speed=slow");
  EXPECT_EQ(s.runs[3].folder, "controller=nmpc,speed=fast");
  EXPECT_EQ(s.runs[3].scenario["controller"].Scalar(), "nmpc");
  EXPECT_EQ(s.runs[3].scenario["command"]["vx"].as<double>(), 1.2);
  EXPECT_EQ(s.runs[3].scenario["duration"].as<double>(), 2.0);
  EXPECT_EQ(s.runs[0].scenario["duration"].as<double>(), 1.0);
}

TEST_F(SweepTest, AnInvalidRunIsReportedBeforeAnythingRuns) {
  std::ofstream(dir_ / "sweep.yaml", std::ios::app) << "    - {label: silly, command.vx: 9}\n";
  const std::string e = configErrorOf([&] { loadSweep((dir_ / "sweep.yaml").string()); });
  EXPECT_NE(e.find("speed=silly"), std::string::npos) << e;
  EXPECT_NE(e.find("command.vx"), std::string::npos) << e;
}

TEST_F(SweepTest, RunsEveryRunOnceAndSkipsFinishedRunsWhenRerun) {
  const Sweep s = loadSweep((dir_ / "sweep.yaml").string());
  SweepOptions so;
  so.executable = fake_;
  so.progress = false;
  // A leftover of an interrupted run: replaced, not counted as finished.
  fs::create_directories(dir_ / "out" / "controller=nmpc,speed=slow.tmp");
  SweepResult r = runSweep(s, so);
  EXPECT_EQ(r.ran, 4);
  EXPECT_EQ(r.skipped, 0);
  EXPECT_EQ(r.failed, 0);
  EXPECT_FALSE(fs::exists(dir_ / "out" / "controller=nmpc,speed=slow.tmp"));
  ASSERT_TRUE(fs::exists(dir_ / "out" / "controller=nmpc,speed=fast" / "scenario.yaml"));
  // Lose one run's result: only that one runs again.
  fs::remove_all(dir_ / "out" / "controller=cmpc-fast,speed=fast");
  r = runSweep(s, so);
  EXPECT_EQ(r.ran, 1);
  EXPECT_EQ(r.skipped, 3);
  writeSweepTables(s);
  std::ifstream csv(dir_ / "out" / "results.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "run,controller,speed,fell,vx");
  std::getline(csv, line);
  EXPECT_EQ(line, "\"controller=cmpc-fast,speed=slow\",cmpc-fast,slow,false,0.6");
  EXPECT_TRUE(fs::exists(dir_ / "out" / "results.md"));
}

}  // namespace
}  // namespace quietstep::sim
