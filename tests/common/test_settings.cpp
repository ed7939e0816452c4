// Tests of described settings (common/settings.h): one describe() serves reading from YAML,
// checking values set in code and echoing; the echo reads back to the same values.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "quietstep/common/settings.h"
#include "quietstep/common/settings_yaml.h"

namespace quietstep {
namespace {

struct Inner {
  Vec3 gains = Vec3(1, 2, 3);
  bool on = true;
};
void describe(SettingsVisitor& v, Inner& s) {
  v.field("gains", s.gains, {0.0, 10.0}, "1/s");
  v.field("on", s.on, "switch");
}

struct Outer {
  double time = 0.25;
  int steps = 20;
  std::string kind = "trot";
  Inner inner;
};
void describe(SettingsVisitor& v, Outer& s) {
  v.field("time", s.time, {0.05, 1.0}, "s");
  v.field("steps", s.steps, {1, 100}, "");
  v.field("kind", s.kind, {"trot", "walk"}, "the gait");
  group(v, "inner", s.inner, "a nested struct");
}

Outer read(const std::string& yaml) {
  Outer o;
  readSettings(YAML::Load(yaml), o);
  return o;
}

std::string readError(const std::string& yaml) {
  try {
    read(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Settings, ReadsOnlyTheNamedKeysOntoTheDefaults) {
  const Outer o = read("steps: 24\ninner: {gains: [4, 5, 6]}");
  EXPECT_EQ(o.steps, 24);
  EXPECT_EQ(o.inner.gains, Vec3(4, 5, 6));
  EXPECT_EQ(o.time, 0.25);
  EXPECT_EQ(o.kind, "trot");
  EXPECT_TRUE(o.inner.on);
}

TEST(Settings, ReadErrorsNameTheFullKey) {
  EXPECT_EQ(readError("time: 2"), "config: time = 2 is out of range [0.05, 1]");
  EXPECT_EQ(readError("inner: {gains: [1, 2, 11]}"), "config: inner.gains[2] = 11 is out of range [0, 10]");
  EXPECT_EQ(readError("inner: {gian: 1}"), "config: unknown key 'inner.gian'");
  EXPECT_EQ(readError("stpes: 3"), "config: unknown key 'stpes'");
  EXPECT_EQ(readError("kind: gallop"), "config: kind = 'gallop' is not one of {trot, walk}");
  EXPECT_EQ(readError("inner: [1, 2]"), "config: 'inner' must be a mapping");
  EXPECT_EQ(readError("inner: {on: maybe}"), "config: inner.on = 'maybe' is not true/false");
}

TEST(Settings, CheckUsesTheSameRangesForValuesSetInCode) {
  Outer o;
  EXPECT_NO_THROW(checkSettings(o));
  o.inner.gains[1] = std::numeric_limits<double>::quiet_NaN();
  try {
    checkSettings(o, "profile");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "config: profile.inner.gains[1] = nan is out of range [0, 10]");
  }
  o = Outer{};
  o.steps = 0;
  EXPECT_THROW(checkSettings(o), ConfigError);
  o = Outer{};
  o.kind = "gallop";
  EXPECT_THROW(checkSettings(o), ConfigError);
}

TEST(Settings, EchoIsCommentedYaml) {
  Outer o;
  o.time = 0.1 + 0.2;
  const std::string text = echoSettings(o);
  EXPECT_NE(text.find("time: 0.30000000000000004"), std::string::npos) << text;
  EXPECT_NE(text.find("# s [0.05, 1]"), std::string::npos) << text;
  EXPECT_NE(text.find("kind: trot"), std::string::npos) << text;
  EXPECT_NE(text.find("# the gait (trot | walk)"), std::string::npos) << text;
  EXPECT_NE(text.find("inner:"), std::string::npos) << text;
  EXPECT_NE(text.find("\n  gains: [1, 2, 3]"), std::string::npos) << text;
  EXPECT_NE(text.find("\n  on: true"), std::string::npos) << text;
}

TEST(Settings, EchoReadsBackExactly) {
  Outer o;
  o.time = 1.0 / 3.0;
  o.steps = 7;
  o.kind = "walk";
  o.inner.gains = Vec3(std::sqrt(2.0), 1e-7, 9.999999999999998);
  o.inner.on = false;
  const Outer back = read(echoSettings(o));
  EXPECT_EQ(back.time, o.time);
  EXPECT_EQ(back.steps, 7);
  EXPECT_EQ(back.kind, "walk");
  EXPECT_EQ(back.inner.gains, o.inner.gains);
  EXPECT_FALSE(back.inner.on);
}

}  // namespace
}  // namespace quietstep
