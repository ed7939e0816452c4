// Controller configuration: the shipped profile equals the embedded defaults, every
// section is read, and bad values give errors that name the key.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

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

TEST(ControllerConfig, ReadsTheConvexMpcWeights) {
  const ControllerConfig c = controllerConfigFromYaml(
      "cmpc:\n  weights: {orientation: [1, 2, 3], position: [4, 5, 6], angular_velocity: [7, 8, 9], velocity: [10, "
      "11, 12]}\n  force_weight: 1.0e-4");
  EXPECT_EQ(c.cmpc.orientation, Vec3(1, 2, 3));
  EXPECT_EQ(c.cmpc.position, Vec3(4, 5, 6));
  EXPECT_EQ(c.cmpc.angular_velocity, Vec3(7, 8, 9));
  EXPECT_EQ(c.cmpc.velocity, Vec3(10, 11, 12));
  EXPECT_DOUBLE_EQ(c.cmpc.force, 1e-4);
}

TEST(ControllerConfig, RejectsBadValuesNamingTheKey) {
  expectErrorMentions("mpc: {horizon: 0}", "mpc.horizon");
  expectErrorMentions("mpc: {dt: -1}", "mpc.dt");
  expectErrorMentions("gait: {type: gallop}", "gait.type");
  expectErrorMentions("swing: {lift_fraction: 1.5}", "swing.lift_fraction");
  expectErrorMentions("wbic: {body: {kp: [1, 2]}}", "wbic.body.kp");
  expectErrorMentions("stance_gains: {kp: [1, 2, .nan]}", "stance_gains.kp");
  expectErrorMentions("safety: {max_roll: abc}", "safety.max_roll");
  expectErrorMentions("body_heigth: 0.3", "body_heigth");  // typo: unknown key
  expectErrorMentions("cmpc: {weights: {pitch: [1]}}", "cmpc.weights.pitch");
  expectErrorMentions("mpc: {friction_coefficient: 0.4}", "mpc.friction_coefficient");  // one key: the root's
  expectErrorMentions("kalman: {foot_radius: 0.02}", "kalman.foot_radius");             // the model's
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
  expectErrorMentions("slip: {min_stance_progress: 0.9}", "slip.min_stance_progress");
  expectErrorMentions("friction_estimate: {margin: 1.5}", "friction_estimate.margin");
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

// config/cmpc.yaml is the echo of the embedded defaults, byte for byte (regenerate it with
// `quietstep run --controller cmpc --echo-config > config/cmpc.yaml`): the listing cannot go stale.
TEST(ControllerConfig, ShippedProfileIsTheEchoOfTheDefaults) {
  std::ifstream in(shippedProfile());
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), echo(ControllerConfig{}));
}

// The echo is a profile: read back, it gives the same values (numbers in their shortest exact form).
TEST(ControllerConfig, EchoReadsBackToTheSameValues) {
  ControllerConfig stairs = loadControllerConfig(projectPath("config/stairs.yaml"));
  stairs.body_height = 0.1 + 0.2;  // 0.30000000000000004: not a short decimal
  const ControllerConfig back = controllerConfigFromYaml(echo(stairs));
  EXPECT_EQ(back.body_height, stairs.body_height);
  EXPECT_EQ(echo(back), echo(stairs));
  EXPECT_EQ(back.terrain.foothold_search.search_radius, 0.10);
  EXPECT_EQ(back.terrain.stair_stance_gains.kd, Vec3(2, 1, 1));
}

// The unknown-ground keys (slippery ground, stumbles, footholds off the tops of objects) are read like
// every other: out of range or of the wrong type, the error names the dotted key.
TEST(ControllerConfig, UnknownGroundKeysAreRangeChecked) {
  for (const auto& [yaml, key] :
       {std::pair{"friction_estimate: {slippery_share: 1.5}", "friction_estimate.slippery_share"},
        std::pair{"nmpc: {slip_weights: {orientation: [10, -1, 300]}}", "nmpc.slip_weights.orientation[1]"},
        std::pair{"contact_detection: {stumble_lift: -0.01}", "contact_detection.stumble_lift"},
        std::pair{"contact_detection: {stumble_max_retries: 1.5}", "contact_detection.stumble_max_retries"},
        std::pair{"terrain: {foothold_search: {height_weight: -2}}", "terrain.foothold_search.height_weight"}}) {
    try {
      controllerConfigFromYaml(yaml);
      FAIL() << "expected ConfigError for " << yaml;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  const ControllerConfig c = controllerConfigFromYaml("friction_estimate: {slippery_share: 1}");
  EXPECT_EQ(c.friction_estimate.slippery_share, 1.0);
  const ControllerConfig seeing = controllerConfigFromYaml(
      "contact_detection: {stumble_lift: 0.1, stumble_max_retries: 1}\nterrain: {foothold_search: {height_weight: 3}}");
  EXPECT_EQ(seeing.contact_detection.stumble_lift, 0.1);
  EXPECT_EQ(seeing.contact_detection.stumble_max_retries, 1);
  EXPECT_EQ(seeing.terrain.foothold_search.height_weight, 3.0);
}

// validate() checks values set in code against the ranges a profile is read with.
TEST(ControllerConfig, ValidateChecksValuesSetInCode) {
  ControllerConfig c;
  c.wbic.foot.kp = Vec3(500, 500, 1e6);
  try {
    validate(c);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("wbic.foot.kp[2]"), std::string::npos) << e.what();
  }
  c = ControllerConfig{};
  c.friction_coefficient = 0.0;
  EXPECT_THROW(validate(c), ConfigError);
  c = ControllerConfig{};
  c.terrain.stair_gait.type = "stand";
  EXPECT_THROW(validate(c), ConfigError);
}

}  // namespace
}  // namespace quietstep::control
