// Scenario files and sweeps: every key read, errors naming the key, expansion and running.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "quietstep/common/build_info.h"
#include "quietstep/common/config_reader.h"
#include "quietstep/common/paths.h"
#include "quietstep/experiments/scenario.h"
#include "quietstep/experiments/sweep.h"

#include <mujoco/mujoco.h>

namespace quietstep::experiments {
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
  push: {force: [0, -300, 0], start: 5.05}
  random_pushes: {count: 2, min_force: 40, max_force: 60, start: 1, end: 5, seed: 3}
mismatch: {payload_mass: 1.5, foot_friction: 0.3}
sensors: {ideal: true, seed: 9, estimator: ground-truth}
sensor_faults: [{kind: frozen-imu, start: 2, duration: 0.5}]
failure: {max_tilt: 0.8}
)");
  const sim::RunOptions o = experiments::scenarioFromYaml(node, "inline");
  EXPECT_EQ(o.scenario_name, "test");
  EXPECT_EQ(o.controller.name, "cmpc-fast");
  EXPECT_NE(o.controller.overrides.find("swing_time: 0.2"), std::string::npos) << o.controller.overrides;
  EXPECT_EQ(o.duration, 7.0);
  ASSERT_EQ(o.command_profile.size(), 2u);
  EXPECT_EQ(o.command_profile[1].yaw_rate, 0.5);
  EXPECT_EQ(o.drag_force, 25.0);
  EXPECT_NEAR(o.drag_angle, M_PI / 6, 1e-12);
  EXPECT_TRUE(o.leash.enabled);
  EXPECT_EQ(o.leash.stiffness, 150.0);
  ASSERT_EQ(o.walk_pushes.size(), 4u);
  EXPECT_EQ(o.walk_pushes[2].force_world, Vec3(0, -300, 0));  // the single push after the random ones
  EXPECT_EQ(o.walk_pushes[2].start, 5.05);
  EXPECT_EQ(o.walk_pushes[2].duration, 0.01);
  EXPECT_EQ(o.walk_pushes[3].force_world, Vec3(0, 80, 0));  // then the listed ones
  for (int i = 0; i < 2; ++i) {
    EXPECT_GE(o.walk_pushes[i].force_world.norm(), 40.0 - 1e-9);
    EXPECT_LE(o.walk_pushes[i].force_world.norm(), 60.0 + 1e-9);
    EXPECT_EQ(o.walk_pushes[i].force_world.z(), 0.0);
  }
  EXPECT_EQ(o.mismatch.payload_mass, 1.5);
  EXPECT_TRUE(o.ideal_sensors);
  EXPECT_EQ(o.seed, 9u);
  EXPECT_EQ(o.controller.estimator, "ground-truth");
  ASSERT_EQ(o.sensor_faults.size(), 1u);
  EXPECT_EQ(o.fall_tilt, 0.8);
  // Random pushes are reproducible from their seed.
  EXPECT_EQ(experiments::scenarioFromYaml(node, "again").walk_pushes[0].force_world, o.walk_pushes[0].force_world);
}

TEST(Scenario, ErrorsNameTheKey) {
  EXPECT_NE(configErrorOf([] { experiments::scenarioFromYaml(YAML::Load("speed: 1"), "f.yaml"); }).find("'speed'"),
            std::string::npos);
  EXPECT_NE(
      configErrorOf([] { experiments::scenarioFromYaml(YAML::Load("controller: mpc9"), "f.yaml"); }).find("controller"),
      std::string::npos);
  const std::string range =
      configErrorOf([] { experiments::scenarioFromYaml(YAML::Load("command: {vx: 9}"), "f.yaml"); });
  EXPECT_NE(range.find("command.vx"), std::string::npos) << range;
  EXPECT_NE(range.find("f.yaml"), std::string::npos) << range;
  EXPECT_NE(configErrorOf([] {
              experiments::scenarioFromYaml(YAML::Load("disturbances: {drag: {force: 25, angel: 3}}"), "f");
            }).find("disturbances.drag.angel"),
            std::string::npos);
  EXPECT_NE(configErrorOf([] {
              experiments::scenarioFromYaml(YAML::Load("sensor_faults: [{kind: gremlin}]"), "f");
            }).find("kind"),
            std::string::npos);
  EXPECT_NE(configErrorOf([] {
              experiments::scenarioFromYaml(YAML::Load("command: [{t: 1}, {t: 0}]"), "f");
            }).find("increase"),
            std::string::npos);
  // Operator cues, the camera, the stair terrain.
  EXPECT_NE(configErrorOf([] {
              experiments::scenarioFromYaml(YAML::Load("operator: [{t: 1, command: jump}]"), "f");
            }).find("operator[0].command"),
            std::string::npos);
  EXPECT_NE(configErrorOf([] {
              experiments::scenarioFromYaml(YAML::Load("operator: [{t: 5, command: go}, {t: 2, command: stop}]"), "f");
            }).find("operator[1].t"),
            std::string::npos);
  EXPECT_NE(configErrorOf([] {
              experiments::scenarioFromYaml(YAML::Load("operator: {t: 1}"), "f");
            }).find("operator must be a list"),
            std::string::npos);
  EXPECT_NE(configErrorOf([] {
              experiments::scenarioFromYaml(YAML::Load("camera: {enabled: true, fps: 30}"), "f");
            }).find("camera.fps"),
            std::string::npos);
  EXPECT_NE(configErrorOf([] {
              experiments::scenarioFromYaml(YAML::Load("terrain: {type: stairs, rise: 0.5}"), "f");
            }).find("terrain.rise"),
            std::string::npos);
  const sim::RunOptions o =
      experiments::scenarioFromYaml(YAML::Load("camera: {enabled: true, rate: 15}\noperator: [{t: 8, command: go}]\n"
                                               "terrain: {type: course, rise: 0.12, tread: 0.5, jitter: true}"),
                                    "f");
  EXPECT_TRUE(o.camera);
  EXPECT_DOUBLE_EQ(o.camera_config.rate, 15.0);
  ASSERT_EQ(o.operator_events.size(), 1u);
  EXPECT_EQ(o.operator_events[0].action, behavior::OperatorAction::kGo);
  EXPECT_DOUBLE_EQ(o.operator_events[0].time, 8.0);
  EXPECT_EQ(o.terrain.type, "course");
  EXPECT_DOUBLE_EQ(o.terrain.rise, 0.12);
  EXPECT_TRUE(o.terrain.jitter);
}

TEST(Scenario, ShippedScenarioFilesLoad) {
  for (const auto& entry : fs::directory_iterator(projectPath("config/scenarios")))
    EXPECT_NO_THROW(experiments::loadScenario(entry.path().string())) << entry.path();
}

// ---- Sweeps ----

class SweepTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("quietstep_sweep_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "base.yaml") << "name: base\nduration: 1\ncommand: {vx: 0.5}\n";
    std::ofstream(dir_ / "sweep.yaml") << "name: t\nbase: " << (dir_ / "base.yaml").string()
                                       << "\nout: " << (dir_ / "out").string()
                                       << "\nmatrix:\n  controller: [cmpc-fast, nmpc]\n"
                                          "  speed:\n    - {label: slow, command.vx: 0.6}\n"
                                          "    - {label: fast, command.vx: 1.2, duration: 2}\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  // A stand-in for the simulation: each run writes a summary.json quoting its scenario's speed.
  static int fakeRun(const sim::RunOptions& run) {
    std::ofstream(run.output_dir + "/summary.json")
        << "{\"fell\": false, \"vx\": " << run.speed << ", \"commit\": \"" << buildCommit() << "\"}\n";
    return 0;
  }
  fs::path dir_;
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

// A subset of a sweep's runs assigned back (as the claims smoke does) keeps each run's own
// scenario: YAML::Node's assignment writes through, so SweepRun copies deeply.
TEST_F(SweepTest, AssigningASubsetOfRunsKeepsEachRunsScenario) {
  Sweep s = loadSweep((dir_ / "sweep.yaml").string());
  const std::vector<SweepRun> subset{s.runs[1], s.runs[3]};
  s.runs = subset;
  ASSERT_EQ(s.runs.size(), 2u);
  EXPECT_EQ(s.runs[0].scenario["controller"].Scalar(), "cmpc-fast");
  EXPECT_EQ(s.runs[0].scenario["command"]["vx"].as<double>(), 1.2);
  EXPECT_EQ(s.runs[1].scenario["controller"].Scalar(), "nmpc");
  s.runs[0].scenario["duration"] = 7.0;  // a copy is independent of the run it came from
  EXPECT_EQ(subset[0].scenario["duration"].as<double>(), 2.0);
}

TEST_F(SweepTest, AnInvalidRunIsReportedBeforeAnythingRuns) {
  std::ofstream(dir_ / "sweep.yaml", std::ios::app) << "    - {label: silly, command.vx: 9}\n";
  const std::string e = configErrorOf([&] { loadSweep((dir_ / "sweep.yaml").string()); });
  EXPECT_NE(e.find("speed=silly"), std::string::npos) << e;
  EXPECT_NE(e.find("command.vx"), std::string::npos) << e;
}

TEST_F(SweepTest, RunsEveryRunOnceAndSkipsFinishedRunsWhenRerun) {
  const Sweep s = loadSweep((dir_ / "sweep.yaml").string());
  experiments::SweepOptions so;
  so.run = fakeRun;
  so.progress = false;
  // A leftover of an interrupted run: replaced, not counted as finished.
  fs::create_directories(dir_ / "out" / "controller=nmpc,speed=slow.tmp");
  experiments::SweepResult r = experiments::runSweep(s, so);
  EXPECT_EQ(r.ran, 4);
  EXPECT_EQ(r.skipped, 0);
  EXPECT_EQ(r.failed, 0);
  EXPECT_FALSE(fs::exists(dir_ / "out" / "controller=nmpc,speed=slow.tmp"));
  ASSERT_TRUE(fs::exists(dir_ / "out" / "controller=nmpc,speed=fast" / "scenario.yaml"));
  // Lose one run's result: only that one runs again.
  fs::remove_all(dir_ / "out" / "controller=cmpc-fast,speed=fast");
  r = experiments::runSweep(s, so);
  EXPECT_EQ(r.ran, 1);
  EXPECT_EQ(r.skipped, 3);
  experiments::writeSweepTables(s);
  std::ifstream csv(dir_ / "out" / "results.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "run,controller,speed,fell,vx,commit");
  std::getline(csv, line);
  EXPECT_EQ(line, "\"controller=cmpc-fast,speed=slow\",cmpc-fast,slow,false,0.6," + std::string(buildCommit()));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "results.md"));
}

// A finished run is kept only if this build ran it on the same scenario: another commit's result, an
// edited scenario, or --force run it again.
TEST_F(SweepTest, StaleRunsRunAgain) {
  Sweep s = loadSweep((dir_ / "sweep.yaml").string());
  experiments::SweepOptions so;
  so.run = fakeRun;
  so.progress = false;
  ASSERT_EQ(experiments::runSweep(s, so).ran, 4);
  const fs::path other = dir_ / "out" / "controller=nmpc,speed=slow" / "summary.json";
  std::ofstream(other) << "{\"fell\": false, \"vx\": 0.6, \"commit\": \"0123456789ab\"}\n";
  s.runs[0].scenario["duration"] = 3.0;  // the first run's scenario changed since
  experiments::SweepResult r = experiments::runSweep(s, so);
  EXPECT_EQ(r.ran, 2);
  EXPECT_EQ(r.skipped, 2);
  so.force = true;
  r = experiments::runSweep(s, so);
  EXPECT_EQ(r.ran, 4);
  EXPECT_EQ(r.skipped, 0);
}

}  // namespace
}  // namespace quietstep::experiments
