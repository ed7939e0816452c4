// The operator's text commands: every accepted form, and a clear error for everything else.
#include <gtest/gtest.h>

#include <string>

#include "quietstep/behavior/operator_command.h"

namespace quietstep::behavior {
namespace {

OperatorCommand parsed(const std::string& line) {
  const ParsedOperatorCommand p = parseOperatorCommand(line);
  EXPECT_TRUE(p.command.has_value()) << line << ": " << p.error;
  EXPECT_EQ(p.error, "") << line;
  return p.command.value_or(OperatorCommand{});
}

std::string errorOf(const std::string& line) {
  const ParsedOperatorCommand p = parseOperatorCommand(line);
  EXPECT_FALSE(p.command.has_value()) << line;
  EXPECT_NE(p.error, "") << line;
  return p.error;
}

TEST(OperatorCommand, EverySimpleWord) {
  EXPECT_EQ(parsed("start").action, OperatorAction::kStart);
  EXPECT_EQ(parsed("go").action, OperatorAction::kGo);
  EXPECT_EQ(parsed("stop").action, OperatorAction::kStop);
  EXPECT_EQ(parsed("e-stop").action, OperatorAction::kEStop);
  EXPECT_EQ(parsed("estop").action, OperatorAction::kEStop);
  EXPECT_EQ(parsed("status").action, OperatorAction::kStatus);
  EXPECT_EQ(parsed("quit").action, OperatorAction::kQuit);
}

TEST(OperatorCommand, CaseBlanksAndLineEndingsDoNotMatter) {
  EXPECT_EQ(parsed("  GO \r\n").action, OperatorAction::kGo);
  EXPECT_EQ(parsed("\tE-Stop\n").action, OperatorAction::kEStop);
  const OperatorCommand c = parsed(" Speed   0.5\t-0.1  0.25 \n");
  EXPECT_EQ(c.action, OperatorAction::kSpeed);
  EXPECT_DOUBLE_EQ(c.velocity.vx, 0.5);
  EXPECT_DOUBLE_EQ(c.velocity.vy, -0.1);
  EXPECT_DOUBLE_EQ(c.velocity.yaw_rate, 0.25);
}

TEST(OperatorCommand, SpeedWithOneTwoOrThreeNumbers) {
  OperatorCommand c = parsed("speed 1.2");
  EXPECT_DOUBLE_EQ(c.velocity.vx, 1.2);
  EXPECT_DOUBLE_EQ(c.velocity.vy, 0.0);
  EXPECT_DOUBLE_EQ(c.velocity.yaw_rate, 0.0);
  c = parsed("speed -0.3 0.2");
  EXPECT_DOUBLE_EQ(c.velocity.vx, -0.3);
  EXPECT_DOUBLE_EQ(c.velocity.vy, 0.2);
  EXPECT_DOUBLE_EQ(c.velocity.yaw_rate, 0.0);
  c = parsed("speed 0 0 -1e-1");
  EXPECT_DOUBLE_EQ(c.velocity.yaw_rate, -0.1);
}

TEST(OperatorCommand, SpeedAtTheLimitIsAcceptedBeyondIsAnError) {
  VelocityLimits limits;
  limits.max_vx = 1.5;
  limits.max_vy = 0.5;
  limits.max_yaw_rate = 2.0;
  EXPECT_TRUE(parseOperatorCommand("speed 1.5 -0.5 2", limits).command.has_value());
  const ParsedOperatorCommand vx = parseOperatorCommand("speed 1.6", limits);
  ASSERT_FALSE(vx.command);
  EXPECT_NE(vx.error.find("VX"), std::string::npos) << vx.error;
  EXPECT_NE(vx.error.find("1.5"), std::string::npos) << vx.error;
  const ParsedOperatorCommand vy = parseOperatorCommand("speed 0 -0.6", limits);
  ASSERT_FALSE(vy.command);
  EXPECT_NE(vy.error.find("VY"), std::string::npos) << vy.error;
  const ParsedOperatorCommand yaw = parseOperatorCommand("speed 0 0 2.5", limits);
  ASSERT_FALSE(yaw.command);
  EXPECT_NE(yaw.error.find("YAW_RATE"), std::string::npos) << yaw.error;
}

TEST(OperatorCommand, MalformedSpeedsNameTheProblem) {
  EXPECT_NE(errorOf("speed").find("1 to 3 numbers"), std::string::npos);
  EXPECT_NE(errorOf("speed 1 2 3 4").find("1 to 3 numbers"), std::string::npos);
  EXPECT_NE(errorOf("speed fast").find("'fast' is not a finite number"), std::string::npos);
  EXPECT_NE(errorOf("speed 1.0m").find("'1.0m'"), std::string::npos);
  EXPECT_NE(errorOf("speed nan").find("not a finite number"), std::string::npos);
  EXPECT_NE(errorOf("speed inf").find("not a finite number"), std::string::npos);
  EXPECT_NE(errorOf("speed 1e999").find("not a finite number"), std::string::npos);
  EXPECT_NE(errorOf("speed 0.5 x").find("VY"), std::string::npos);
}

TEST(OperatorCommand, UnknownEmptyAndExtraWordsAreErrors) {
  EXPECT_NE(errorOf("").find("empty command"), std::string::npos);
  EXPECT_NE(errorOf(" \r\n").find("empty command"), std::string::npos);
  const std::string unknown = errorOf("jump");
  EXPECT_NE(unknown.find("unknown command 'jump'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("e-stop"), std::string::npos) << unknown;  // lists the forms
  EXPECT_NE(errorOf("go now").find("go takes no arguments"), std::string::npos);
  EXPECT_NE(errorOf("e-stop please").find("takes no arguments"), std::string::npos);
  EXPECT_NE(errorOf("gogo").find("unknown command"), std::string::npos);
  EXPECT_NE(errorOf(std::string("go\0", 3)).find("unknown command"), std::string::npos);
}

TEST(OperatorCommand, ActionNamesRoundTrip) {
  for (OperatorAction a : {OperatorAction::kStart, OperatorAction::kGo, OperatorAction::kStop, OperatorAction::kEStop,
                           OperatorAction::kStatus, OperatorAction::kQuit})
    EXPECT_EQ(parsed(std::string(toString(a))).action, a);
  EXPECT_EQ(parsed(std::string(toString(OperatorAction::kSpeed)) + " 0").action, OperatorAction::kSpeed);
  EXPECT_NE(operatorCommandForms().find("speed VX [VY [YAW_RATE]]"), std::string::npos);
}

}  // namespace
}  // namespace quietstep::behavior
