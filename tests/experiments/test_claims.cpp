// Claims as data (experiments/claims.h): every kind of check on runs made up by hand, the verdicts,
// and the file's errors; the shipped claims and report plan load and name experiments that exist.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "quietstep/common/config_reader.h"
#include "quietstep/common/paths.h"
#include "quietstep/experiments/claims.h"
#include "quietstep/experiments/report.h"

namespace quietstep::experiments {
namespace {

ClaimRun run(const Labels& labels, const std::string& summary_json) { return {labels, YAML::Load(summary_json)}; }

Claim claim(const std::string& check, const std::string& metric, const std::string& op, double threshold) {
  Claim c;
  c.id = "test";
  c.check = check;
  c.metric = metric;
  c.op = op;
  c.threshold = threshold;
  c.status = "met";
  return c;
}

TEST(Claims, AllTakesTheWorstRunAndBooleansAsNumbers) {
  const std::vector<ClaimRun> runs = {run({{"c", "a"}}, "{roll: 0.1, fell: false}"),
                                      run({{"c", "b"}}, "{roll: 0.3, fell: false}"),
                                      run({{"c", "x"}}, "{roll: 0.9, fell: true}")};
  Claim c = claim("all", "roll", "<=", 0.5);
  ClaimResult r = evaluateClaim(c, runs);
  EXPECT_FALSE(r.holds);
  EXPECT_DOUBLE_EQ(r.measured, 0.9);
  c.where = {{"c", {"b"}}};
  r = evaluateClaim(c, runs);
  EXPECT_TRUE(r.holds);
  EXPECT_EQ(r.runs, 1);
  c.where = {{"c", {"a", "b"}}};  // any of a list of labels
  r = evaluateClaim(c, runs);
  EXPECT_TRUE(r.holds);
  EXPECT_EQ(r.runs, 2);
  EXPECT_DOUBLE_EQ(r.measured, 0.3);
  c = claim("all", "fell", "==", 0);
  EXPECT_FALSE(evaluateClaim(c, runs).holds);
  c.where = {{"c", {"a"}}};
  EXPECT_TRUE(evaluateClaim(c, runs).holds);
}

// For ==, the worst value is the one furthest from the threshold, wherever it comes in the runs.
TEST(Claims, AllEqualityReportsTheRunThatMissesIt) {
  const std::vector<ClaimRun> runs = {run({{"s", "1"}}, "{side_touchdowns: 0}"),
                                      run({{"s", "2"}}, "{side_touchdowns: 2}"),
                                      run({{"s", "3"}}, "{side_touchdowns: 0}")};
  const ClaimResult r = evaluateClaim(claim("all", "side_touchdowns", "==", 0), runs);
  EXPECT_FALSE(r.holds);
  EXPECT_DOUBLE_EQ(r.measured, 2.0);
  EXPECT_EQ(r.measured_text, "worst 2");
}

TEST(Claims, LabelsMatchNeedsEveryWantedAxis) {
  const Labels run = {{"controller", "nmpc"}, {"seed", "101"}};
  EXPECT_TRUE(labelsMatch(run, Labels{}));
  EXPECT_TRUE(labelsMatch(run, Labels{{"seed", "101"}}));
  EXPECT_FALSE(labelsMatch(run, Labels{{"seed", "102"}}));
  EXPECT_FALSE(labelsMatch(run, Labels{{"terrain", "boxes"}}));
  EXPECT_TRUE(labelsMatch(run, LabelChoices{{"seed", {"102", "101"}}}));
  EXPECT_FALSE(labelsMatch(run, LabelChoices{{"seed", {"102", "103"}}}));
  EXPECT_FALSE(labelsMatch(run, LabelChoices{{"controller", {"nmpc"}}, {"terrain", {"boxes"}}}));
}

TEST(Claims, CountIsTheShareOfRunsThatSatisfyIt) {
  std::vector<ClaimRun> runs;
  for (int i = 0; i < 20; ++i) runs.push_back(run({{"seed", std::to_string(i)}}, i == 7 ? "{ok: false}" : "{ok: true}"));
  Claim c = claim("count", "ok", "==", 1);
  c.at_least = 0.95;
  ClaimResult r = evaluateClaim(c, runs);
  EXPECT_TRUE(r.holds);  // 19 of 20
  EXPECT_DOUBLE_EQ(r.measured, 0.95);
  EXPECT_EQ(r.measured_text, "19 / 20");
  c.at_least = 1.0;
  EXPECT_FALSE(evaluateClaim(c, runs).holds);
}

TEST(Claims, DifferenceAndRatioCompareAAndBInEveryGroup) {
  const std::vector<ClaimRun> runs = {
      run({{"ctl", "nmpc"}, {"swing", "0.2"}}, "{roll: 0.02}"), run({{"ctl", "cmpc"}, {"swing", "0.2"}}, "{roll: 0.10}"),
      run({{"ctl", "nmpc"}, {"swing", "0.3"}}, "{roll: 0.09}"), run({{"ctl", "cmpc"}, {"swing", "0.3"}}, "{roll: 0.12}")};
  Claim c = claim("ratio", "roll", "<=", 0.5);
  c.group_by = {"swing"};
  c.a = {{"ctl", "nmpc"}};
  c.b = {{"ctl", "cmpc"}};
  ClaimResult r = evaluateClaim(c, runs);
  EXPECT_FALSE(r.holds);  // 0.75 at swing 0.3
  EXPECT_DOUBLE_EQ(r.measured, 0.09 / 0.12);
  EXPECT_NE(r.measured_text.find("swing=0.3"), std::string::npos) << r.measured_text;
  c.threshold = 0.8;
  EXPECT_TRUE(evaluateClaim(c, runs).holds);
  c.check = "difference";
  c.op = "<=";
  c.threshold = -0.05;
  r = evaluateClaim(c, runs);
  EXPECT_FALSE(r.holds);
  EXPECT_NEAR(r.measured, -0.03, 1e-12);  // the group furthest from the threshold
}

TEST(Claims, MissingResultsAreAProblemNotAPass) {
  const std::vector<ClaimRun> runs = {run({{"c", "a"}}, "{x: 1}"), {{{"c", "b"}}, YAML::Node()}};
  const Claim c = claim("all", "x", ">=", 0);
  const ClaimResult r = evaluateClaim(c, runs);
  EXPECT_FALSE(r.holds);
  EXPECT_NE(r.problem.find("c=b"), std::string::npos) << r.problem;
  Claim none = c;
  none.where = {{"c", {"z"}}};
  EXPECT_NE(evaluateClaim(none, runs).problem, "");
}

TEST(Claims, VerdictsTellMetOpenAndRegression) {
  Claim c = claim("all", "x", ">=", 0);
  ClaimResult holds, fails;
  holds.holds = true;
  EXPECT_EQ(verdict(c, holds), "met");
  EXPECT_EQ(verdict(c, fails), "FAILED");
  EXPECT_TRUE(isRegression(c, fails));
  c.status = "open";
  EXPECT_EQ(verdict(c, fails), "open");
  EXPECT_EQ(verdict(c, holds), "open: now holds");
  EXPECT_FALSE(isRegression(c, fails));
}

TEST(Claims, FileErrorsNameTheClaim) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / "quietstep_claims_test.yaml";
  std::ofstream(p) << "claims:\n  - {id: a, claim: x, experiment: e1, check: all, metric: m, op: '<', threshold: 1, "
                      "status: met}\n  - {id: b, claim: x, experiment: e1, check: sometimes, metric: m, op: '<', "
                      "status: met}\n";
  try {
    loadClaims(p.string());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("claims[1].check"), std::string::npos) << e.what();
  }
  std::ofstream(p) << "claims:\n  - {id: a, claim: x, experiment: e1, check: ratio, metric: m, op: '<', status: met}\n";
  EXPECT_THROW(loadClaims(p.string()), ConfigError);  // a ratio needs a and b
  std::ofstream(p) << "claims:\n  - {id: a, claim: x, experiment: e1, check: all, metric: m, op: '<', threshold: 1, "
                      "status: met, where: {c: []}}\n";
  try {
    loadClaims(p.string());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("claims[0].where.c must list at least one label"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove(p);
}

// Every shipped claim names an experiment of the plan, and its labels are axes of that sweep.
TEST(Claims, ShippedClaimsNameExperimentsAndAxesThatExist) {
  ReportOptions o;
  const std::vector<Experiment> plan = loadReportPlan(o);
  const std::vector<Claim> claims = loadClaims(projectPath(o.claims));
  EXPECT_GE(claims.size(), 15u);
  for (const Claim& c : claims) {
    const Experiment* e = nullptr;
    for (const Experiment& x : plan)
      if (x.id == c.experiment) e = &x;
    ASSERT_NE(e, nullptr) << c.id << ": " << c.experiment;
    LabelChoices named = c.where;
    for (const Labels* labels : {&c.a, &c.b, &c.smoke})
      for (const auto& [axis, label] : *labels) named[axis].push_back(label);
    for (const auto& [axis, labels] : named)
      for (const std::string& label : labels) {
        bool found = false;
        for (const SweepRun& run : e->sweep.runs)
          for (const auto& [a, l] : run.labels) found = found || (a == axis && l == label);
        EXPECT_TRUE(found) << c.id << ": no run of " << c.experiment << " has " << axis << "=" << label;
      }
  }
}

}  // namespace
}  // namespace quietstep::experiments
