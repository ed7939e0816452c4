// Controller configuration: the shipped profile equals the embedded defaults, every
// section is read, and bad values give errors that name the key.
#include <gtest/gtest.h>

#include "quietstep/common/config_reader.h"
#include "quietstep/common/paths.h"
#include "quietstep/control/controller_config.h"

namespace quietstep::control {
namespace {

std::string shippedProfile() { return std::string(QUIETSTEP_SOURCE_DIR) + "/config/cmpc.yaml"; }

void expectErrorMentions(const std::string& yaml, const std::string& fragment) {
  try {
    controllerConfigFromYaml(yaml);
    FAIL() << "expected ConfigError for: " << yaml;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(ControllerConfig, ShippedProfileEqualsEmbeddedDefaults) {
  EXPECT_EQ(echo(loadControllerConfig(shippedProfile())), echo(ControllerConfig{}));
}

TEST(ControllerConfig, OverridesOnlyWhatIsNamed) {
  const ControllerConfig c = controllerConfigFromYaml("gait: {swing_time: 0.3, stance_time: 0.3}\nmpc: {horizon: 24}");
  EXPECT_DOUBLE_EQ(c.gait.swing_time, 0.3);
  EXPECT_EQ(c.mpc.horizon, 24);
  EXPECT_DOUBLE_EQ(c.mpc.dt, ControllerConfig{}.mpc.dt);
  EXPECT_EQ(c.gait.type, "trot");
}

TEST(ControllerConfig, ReadsMpcWeightsInCheetahOrder) {
  const ControllerConfig c = controllerConfigFromYaml(
      "mpc:\n  weights: {orientation: [1, 2, 3], position: [4, 5, 6], angular_velocity: [7, 8, 9], velocity: [10, "
      "11, 12]}");
  for (int i = 0; i < 12; ++i) EXPECT_DOUBLE_EQ(c.mpc.weights[i], i + 1.0);
}

TEST(ControllerConfig, RejectsBadValuesNamingTheKey) {
  expectErrorMentions("mpc: {horizon: 0}", "mpc.horizon");
  expectErrorMentions("mpc: {dt: -1}", "mpc.dt");
  expectErrorMentions("gait: {type: gallop}", "gait.type");
  expectErrorMentions("swing: {lift_fraction: 1.5}", "swing.lift_fraction");
  expectErrorMentions("wbic: {kp_body: [1, 2]}", "wbic.kp_body");
  expectErrorMentions("stance_gains: {kp: [1, 2, .nan]}", "stance_gains.kp");
  expectErrorMentions("safety: {max_roll: abc}", "safety.max_roll");
  expectErrorMentions("body_heigth: 0.3", "body_heigth");  // typo: unknown key
  expectErrorMentions("mpc: {weights: {pitch: [1]}}", "mpc.weights.pitch");
  expectErrorMentions("gait: [1, 2]", "gait");
  expectErrorMentions("mpc: {horizon: [", "invalid YAML");
}

TEST(ControllerConfig, CrossFieldChecks) {
  expectErrorMentions("mpc: {horizon: 2, dt: 0.025}", "horizon");  // shorter than one swing
  expectErrorMentions("control_dt: 0.005\nmpc: {dt: 0.004}", "mpc.dt");
}

// The stair profile: perception, the guide, the stair gait and gains; bad stair keys are named.
TEST(ControllerConfig, StairProfileAndItsErrors) {
  const ControllerConfig c = loadControllerConfig(projectPath("config/stairs.yaml"));
  EXPECT_TRUE(c.terrain.perception);
  EXPECT_TRUE(c.terrain.stair_guide);
  EXPECT_EQ(c.terrain.stair_gait.type, "walk");
  EXPECT_EQ(c.terrain.stair_stance_gains.kd, Vec3(2, 1, 1));  // the paper's stair Kd
  EXPECT_DOUBLE_EQ(c.terrain.guide.climb_speed, 0.2);
  EXPECT_DOUBLE_EQ(c.swing.step_up_delay, 0.15);
  expectErrorMentions("terrain: {stair_guide: true}", "terrain.stair_guide needs terrain.perception");
  expectErrorMentions("terrain: {guide: {climb_sped: 0.2}}", "terrain.guide.climb_sped");
  expectErrorMentions("terrain: {stair_gait: {type: stand}}", "terrain.stair_gait.type");
  expectErrorMentions("swing: {step_up_delay: 0.4}", "step_up_delay");
  EXPECT_DOUBLE_EQ(c.terrain.guide.step_on_distance, 0.45);
  expectErrorMentions("terrain: {guide: {step_on_distance: 0.0}}", "terrain.guide.step_on_distance");
  expectErrorMentions("terrain: {guide: {align_gain: -1}}", "terrain.guide.align_gain");
  expectErrorMentions("terrain: {guide: {align_max_rate: 2}}", "terrain.guide.align_max_rate");
}

TEST(ControllerConfig, MissingFileNamesIt) {
  try {
    loadControllerConfig("/no/such/profile.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/profile.yaml"), std::string::npos);
  }
}

TEST(ControllerConfig, EchoListsEverySection) {
  const std::string text = echo(ControllerConfig{});
  for (const char* section : {"gait:", "swing:", "foothold:", "mpc:", "wbic:", "stance_gains:", "swing_gains:",
                              "stand_up:", "safety:", "command_limits:", "terrain:"})
    EXPECT_NE(text.find(section), std::string::npos) << section;
}

}  // namespace
}  // namespace quietstep::control
