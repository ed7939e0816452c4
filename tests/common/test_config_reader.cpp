// Tests of the validated YAML reader: each type reads, absent keys keep their default,
// and every kind of bad input is a ConfigError whose message names the full dotted key.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <string>

#include "quietstep/common/config_reader.h"

namespace quietstep {
namespace {

// Runs `f`, expects a ConfigError and returns its message ("" if none was thrown).
std::string configErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected ConfigError, got another exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected ConfigError, nothing was thrown";
  return "";
}

#define EXPECT_CONFIG_ERROR_NAMING(statement, text)                                              \
  do {                                                                                           \
    const std::string message_ = configErrorOf([&] { statement; });                              \
    EXPECT_NE(message_.find(text), std::string::npos) << "message '" << message_ << "' lacks '" \
                                                      << (text) << "'";                          \
  } while (false)

// The reader for `mpc` inside a document, as the controller config uses it.
ConfigReader mpcReader(const YAML::Node& doc) { return ConfigReader(doc, "").child("mpc"); }

TEST(ConfigReader, ReadsNumbersIntsBoolsAndStrings) {
  const YAML::Node doc = YAML::Load("dt: 0.025\nneg: -3.5e-2\nwhole: 4\nhorizon: 12\nflag: true\noff: false\n"
                                    "solver: nmpc\n");
  ConfigReader r(doc, "");
  double dt = 0.0, neg = 0.0, whole = 0.0;
  int horizon = 0;
  bool flag = false, off = true;
  std::string solver = "cmpc";
  r.read("dt", dt, 0.0, 1.0);
  r.read("neg", neg, -1.0, 1.0);
  r.read("whole", whole, 0.0, 10.0);  // an integer literal is a valid number
  r.read("horizon", horizon, 1, 100);
  r.read("flag", flag);
  r.read("off", off);
  r.read("solver", solver, {"cmpc", "nmpc"});
  EXPECT_DOUBLE_EQ(dt, 0.025);
  EXPECT_DOUBLE_EQ(neg, -0.035);
  EXPECT_DOUBLE_EQ(whole, 4.0);
  EXPECT_EQ(horizon, 12);
  EXPECT_TRUE(flag);
  EXPECT_FALSE(off);
  EXPECT_EQ(solver, "nmpc");
  EXPECT_NO_THROW(r.rejectUnknownKeys());
}

TEST(ConfigReader, RangeBoundsAreInclusive) {
  ConfigReader r(YAML::Load("lo: 1.0\nhi: 2.0\nn_lo: 1\nn_hi: 100"), "");
  double lo = 0, hi = 0;
  int n_lo = 0, n_hi = 0;
  EXPECT_NO_THROW(r.read("lo", lo, 1.0, 2.0));
  EXPECT_NO_THROW(r.read("hi", hi, 1.0, 2.0));
  EXPECT_NO_THROW(r.read("n_lo", n_lo, 1, 100));
  EXPECT_NO_THROW(r.read("n_hi", n_hi, 1, 100));
  EXPECT_EQ(lo, 1.0);
  EXPECT_EQ(hi, 2.0);
  EXPECT_EQ(n_lo, 1);
  EXPECT_EQ(n_hi, 100);
}

TEST(ConfigReader, StringWithEmptyAllowedSetAcceptsAnything) {
  ConfigReader r(YAML::Load("name: anything goes"), "");
  std::string name;
  r.read("name", name, {});
  EXPECT_EQ(name, "anything goes");
}

TEST(ConfigReader, ReadsVec3AndVec4) {
  ConfigReader r(YAML::Load("w3: [1, -2.5, 3e1]\nw4: [0.1, 0.2, 0.3, 0.4]"), "");
  Vec3 w3 = Vec3::Zero();
  Vec4 w4 = Vec4::Zero();
  r.read("w3", w3, -100.0, 100.0);
  r.read("w4", w4, 0.0, 1.0);
  EXPECT_EQ(w3, Vec3(1.0, -2.5, 30.0));
  EXPECT_EQ(w4, Vec4(0.1, 0.2, 0.3, 0.4));
}

TEST(ConfigReader, AbsentKeysKeepTheDefaults) {
  ConfigReader r(YAML::Load("other: 1"), "");
  double d = 0.7;
  int i = 42;
  bool b = true;
  std::string s = "cmpc";
  Vec3 v3(1, 2, 3);
  Vec4 v4(4, 5, 6, 7);
  r.read("d", d, 0.0, 1.0);
  r.read("i", i, 0, 100);
  r.read("b", b);
  r.read("s", s, {"cmpc", "nmpc"});
  r.read("v3", v3, 0.0, 10.0);
  r.read("v4", v4, 0.0, 10.0);
  EXPECT_EQ(d, 0.7);
  EXPECT_EQ(i, 42);
  EXPECT_TRUE(b);
  EXPECT_EQ(s, "cmpc");
  EXPECT_EQ(v3, Vec3(1, 2, 3));
  EXPECT_EQ(v4, Vec4(4, 5, 6, 7));
  EXPECT_FALSE(r.has("d"));
  EXPECT_TRUE(r.has("other"));
}

TEST(ConfigReader, AbsentChildIsAnEmptyReader) {
  ConfigReader r(YAML::Load("a: 1"), "");
  double a = 0;
  r.read("a", a, 0.0, 2.0);
  ConfigReader c = r.child("missing");
  double x = 3.0;
  c.read("x", x, 0.0, 10.0);
  EXPECT_EQ(x, 3.0);
  EXPECT_NO_THROW(c.rejectUnknownKeys());
  EXPECT_NO_THROW(r.rejectUnknownKeys());
}

TEST(ConfigReader, EmptyDocumentKeepsDefaults) {
  ConfigReader r(YAML::Load(""), "");
  double d = 0.5;
  r.read("d", d, 0.0, 1.0);
  EXPECT_EQ(d, 0.5);
  EXPECT_NO_THROW(r.rejectUnknownKeys());
}

TEST(ConfigReaderErrors, OutOfRangeNamesTheFullKeyAndRange) {
  const YAML::Node doc = YAML::Load("mpc:\n  horizon: 0\n  dt: 0.5\n");
  ConfigReader mpc = mpcReader(doc);
  int horizon = 10;
  double dt = 0.025;
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("horizon", horizon, 1, 100), "mpc.horizon");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("horizon", horizon, 1, 100), "[1, 100]");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("dt", dt, 0.002, 0.1), "mpc.dt");
  // A failed read leaves the default.
  EXPECT_EQ(horizon, 10);
  EXPECT_EQ(dt, 0.025);
}

TEST(ConfigReaderErrors, PrefixOfTheRootReaderIsPartOfThePath) {
  ConfigReader root(YAML::Load("mpc:\n  weights:\n    orientation: [1, 2, -3]\n"), "controller");
  ConfigReader weights = root.child("mpc").child("weights");
  Vec3 w = Vec3::Zero();
  EXPECT_CONFIG_ERROR_NAMING(weights.read("orientation", w, 0.0, 1e6), "controller.mpc.weights.orientation[2]");
}

TEST(ConfigReaderErrors, WrongTypes) {
  const YAML::Node doc = YAML::Load(
      "mpc:\n  dt: fast\n  horizon: 1.5\n  big: 99999999999\n  flag: maybe\n  list_for_number: [1, 2]\n"
      "  map_for_int: {a: 1}\n  list_for_string: [a]\n");
  ConfigReader mpc = mpcReader(doc);
  double d = 0;
  int i = 0;
  bool b = false;
  std::string s;
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("dt", d, 0.0, 1.0), "mpc.dt");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("horizon", i, 1, 100), "mpc.horizon");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("big", i, 0, 1000), "mpc.big");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("flag", b), "mpc.flag");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("list_for_number", d, 0.0, 10.0), "mpc.list_for_number");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("map_for_int", i, 0, 10), "mpc.map_for_int");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("list_for_string", s, {}), "mpc.list_for_string");
}

TEST(ConfigReaderErrors, StringNotInAllowedSetListsTheChoices) {
  ConfigReader mpc = mpcReader(YAML::Load("mpc:\n  solver: qpoases\n"));
  std::string solver = "cmpc";
  const std::string message = configErrorOf([&] { mpc.read("solver", solver, {"cmpc", "nmpc"}); });
  EXPECT_NE(message.find("mpc.solver"), std::string::npos) << message;
  EXPECT_NE(message.find("qpoases"), std::string::npos) << message;
  EXPECT_NE(message.find("cmpc"), std::string::npos) << message;
  EXPECT_NE(message.find("nmpc"), std::string::npos) << message;
  EXPECT_EQ(solver, "cmpc");
}

TEST(ConfigReaderErrors, NonFiniteNumbers) {
  const YAML::Node doc = YAML::Load("mpc:\n  a: .nan\n  b: .inf\n  c: -.inf\n  v: [1, .nan, 2]\n  w: [1, 2, .inf, 0]\n");
  ConfigReader mpc = mpcReader(doc);
  double d = 1.0;
  Vec3 v = Vec3::Zero();
  Vec4 w = Vec4::Zero();
  // Wide ranges: the infinities must be rejected for being non-finite, not only by the bounds.
  const double big = std::numeric_limits<double>::max();
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("a", d, -big, big), "mpc.a");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("b", d, -big, big), "mpc.b");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("c", d, -big, big), "mpc.c");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("v", v, -big, big), "mpc.v[1]");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("w", w, -big, big), "mpc.w[2]");
  EXPECT_EQ(d, 1.0);
  EXPECT_EQ(v, Vec3::Zero());
  EXPECT_EQ(w, Vec4::Zero());
}

TEST(ConfigReaderErrors, WrongListLengthOrNotAList) {
  const YAML::Node doc = YAML::Load("mpc:\n  short: [1, 2]\n  long: [1, 2, 3, 4]\n  scalar: 3\n  four: [1, 2, 3]\n"
                                    "  text: [1, x, 3]\n");
  ConfigReader mpc = mpcReader(doc);
  Vec3 v(7, 8, 9);
  Vec4 w = Vec4::Zero();
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("short", v, -10.0, 10.0), "mpc.short");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("long", v, -10.0, 10.0), "mpc.long");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("scalar", v, -10.0, 10.0), "mpc.scalar");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("four", w, -10.0, 10.0), "mpc.four");
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("text", v, -10.0, 10.0), "mpc.text[1]");
  EXPECT_EQ(v, Vec3(7, 8, 9));
}

TEST(ConfigReaderErrors, VectorElementOutOfRange) {
  ConfigReader mpc = mpcReader(YAML::Load("mpc:\n  v: [0.5, 0.5, 1.5]\n"));
  Vec3 v = Vec3::Zero();
  EXPECT_CONFIG_ERROR_NAMING(mpc.read("v", v, 0.0, 1.0), "mpc.v[2]");
  EXPECT_EQ(v, Vec3::Zero());
}

TEST(ConfigReaderErrors, NonMappingNode) {
  EXPECT_CONFIG_ERROR_NAMING(ConfigReader(YAML::Load("[1, 2, 3]"), "controller"), "controller");
  EXPECT_CONFIG_ERROR_NAMING(ConfigReader(YAML::Load("just text"), ""), "<root>");
  ConfigReader mpc = mpcReader(YAML::Load("mpc:\n  weights: 3\n"));
  EXPECT_CONFIG_ERROR_NAMING(mpc.child("weights"), "mpc.weights");
  EXPECT_CONFIG_ERROR_NAMING(ConfigReader(YAML::Load("mpc: [1, 2]"), "").child("mpc"), "'mpc'");
}

TEST(ConfigReaderErrors, UnknownKeysNameTheFullPath) {
  const YAML::Node doc = YAML::Load("mpc:\n  horizon: 10\n  horzion: 12\n");
  ConfigReader root(doc, "");
  ConfigReader mpc = root.child("mpc");
  int horizon = 0;
  mpc.read("horizon", horizon, 1, 100);
  EXPECT_CONFIG_ERROR_NAMING(mpc.rejectUnknownKeys(), "mpc.horzion");
  // The root used its only key (through child()), so it has none unknown.
  EXPECT_NO_THROW(root.rejectUnknownKeys());
}

TEST(ConfigReaderErrors, UnknownKeyAtTheRoot) {
  ConfigReader root(YAML::Load("control_dt: 0.002\ncontrl_dt: 0.002\n"), "");
  double dt = 0;
  root.read("control_dt", dt, 0.0, 1.0);
  EXPECT_CONFIG_ERROR_NAMING(root.rejectUnknownKeys(), "'contrl_dt'");
}

TEST(ConfigReaderErrors, KeyNeverReadIsUnknownEvenIfValid) {
  ConfigReader root(YAML::Load("a: 1\nb: 2\n"), "sim");
  double a = 0;
  root.read("a", a, 0.0, 5.0);
  EXPECT_CONFIG_ERROR_NAMING(root.rejectUnknownKeys(), "sim.b");
}

class YamlFileTest : public ::testing::Test {
 protected:
  std::string writeFile(const std::string& name, const std::string& text) {
    const std::string path = ::testing::TempDir() + "quietstep_config_reader_" + name;
    std::ofstream(path) << text;
    return path;
  }
};

TEST_F(YamlFileTest, LoadsAValidFile) {
  const std::string path = writeFile("valid.yaml", "mpc:\n  horizon: 16\n");
  const YAML::Node doc = loadYamlFile(path);
  int horizon = 0;
  ConfigReader(doc, "").child("mpc").read("horizon", horizon, 1, 100);
  EXPECT_EQ(horizon, 16);
}

TEST_F(YamlFileTest, MissingFileNamesTheFile) {
  const std::string path = ::testing::TempDir() + "quietstep_no_such_config.yaml";
  EXPECT_CONFIG_ERROR_NAMING(loadYamlFile(path), path);
}

TEST_F(YamlFileTest, MalformedYamlIsAConfigErrorNamingTheFile) {
  const std::string unclosed = writeFile("unclosed.yaml", "mpc:\n  weights: [1, 2\n  horizon: 3\n");
  EXPECT_CONFIG_ERROR_NAMING(loadYamlFile(unclosed), unclosed);
  const std::string bad_indent = writeFile("bad_indent.yaml", "a: 1\n b: 2\n");
  EXPECT_CONFIG_ERROR_NAMING(loadYamlFile(bad_indent), bad_indent);
}

TEST_F(YamlFileTest, ADuplicateKeyIsNamed) {
  const std::string top = writeFile("duplicate_top.yaml", "mpc:\n  horizon: 16\nmpc:\n  horizon: 8\n");
  EXPECT_CONFIG_ERROR_NAMING(loadYamlFile(top), "'mpc' twice");
  const std::string nested = writeFile("duplicate_nested.yaml", "gait:\n  swing_time: 0.3\n  swing_time: 0.2\n");
  EXPECT_CONFIG_ERROR_NAMING(loadYamlFile(nested), "'gait.swing_time' twice");
  const std::string in_list = writeFile("duplicate_list.yaml", "pushes:\n  - {start: 1, start: 2}\n");
  EXPECT_CONFIG_ERROR_NAMING(loadYamlFile(in_list), "'pushes[0].start' twice");
  // The same key in two different mappings is fine.
  EXPECT_NO_THROW(loadYamlFile(writeFile("same_key.yaml", "a: {x: 1}\nb: {x: 2}\n")));
}

TEST_F(YamlFileTest, AnEmptyFileADirectoryAndAHugeFileAreNamed) {
  const std::string empty = writeFile("empty.yaml", "# only a comment\n");
  EXPECT_CONFIG_ERROR_NAMING(loadYamlFile(empty), empty + "' is empty");
  EXPECT_CONFIG_ERROR_NAMING(loadYamlFile(::testing::TempDir()), "is a directory");
  const std::string huge = writeFile("huge.yaml", "a: \"" + std::string(2 << 20, 'x') + "\"\n");
  EXPECT_CONFIG_ERROR_NAMING(loadYamlFile(huge), "at most 1 MiB");
}

}  // namespace
}  // namespace quietstep
