// The hand-written JSON pieces of the summaries: numbers (null when not finite) and strings.
#include <gtest/gtest.h>

#include <limits>

#include "quietstep/common/json.h"

namespace quietstep {
namespace {

TEST(Json, NumbersWithTheirDigitsAndNullWhenNotFinite) {
  EXPECT_EQ(jsonNumber(1.23456789, 6), "1.23457");
  EXPECT_EQ(jsonNumber(1.23456789, 15), "1.23456789");
  EXPECT_EQ(jsonNumber(-0.5, 6), "-0.5");
  EXPECT_EQ(jsonNumber(std::numeric_limits<double>::infinity(), 6), "null");
  EXPECT_EQ(jsonNumber(-std::numeric_limits<double>::infinity(), 6), "null");
  EXPECT_EQ(jsonNumber(std::numeric_limits<double>::quiet_NaN(), 15), "null");
}

TEST(Json, StringsAreQuotedAndEscaped) {
  EXPECT_EQ(jsonString("walk"), "\"walk\"");
  EXPECT_EQ(jsonString("a \"b\" c\\d"), "\"a \\\"b\\\" c\\\\d\"");
  EXPECT_EQ(jsonString("line1\nline2\r"), "\"line1 line2 \"");
  EXPECT_EQ(jsonString(""), "\"\"");
}

}  // namespace
}  // namespace quietstep
