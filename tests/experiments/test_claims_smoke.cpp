// The claims smoke CI runs: for each experiment, the met claims that name smoke runs
// (config/claims.yaml) are checked on those runs alone, run here as the report runs them. A few
// evaluation seeds per claim, asserting the same thresholds as the full report (`slow` tier).
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "quietstep/common/paths.h"
#include "quietstep/experiments/claims.h"
#include "quietstep/experiments/report.h"

namespace quietstep::experiments {
namespace {

namespace fs = std::filesystem;

Labels labelsOf(const SweepRun& run) { return {run.labels.begin(), run.labels.end()}; }

std::vector<Claim> smokeClaims(const std::string& experiment) {
  std::vector<Claim> out;
  for (const Claim& c : loadClaims(projectPath(ReportOptions{}.claims)))
    if (c.experiment == experiment && c.status == "met" && !c.smoke.empty()) out.push_back(c);
  return out;
}

std::vector<std::string> smokeExperiments() {
  std::set<std::string> ids;
  for (const Claim& c : loadClaims(projectPath(ReportOptions{}.claims)))
    if (c.status == "met" && !c.smoke.empty()) ids.insert(c.experiment);
  return {ids.begin(), ids.end()};
}

class ClaimsSmoke : public ::testing::TestWithParam<std::string> {};

TEST_P(ClaimsSmoke, MetClaimsHoldOnTheirSmokeRuns) {
  ReportOptions o;
  o.out_dir = (fs::temp_directory_path() / ("quietstep_claims_smoke_" + GetParam())).string();
  fs::remove_all(o.out_dir);
  std::vector<Experiment> plan = loadReportPlan(o);
  Experiment* experiment = nullptr;
  for (Experiment& e : plan)
    if (e.id == GetParam()) experiment = &e;
  ASSERT_NE(experiment, nullptr);
  const std::vector<Claim> claims = smokeClaims(GetParam());
  std::vector<SweepRun> runs;
  for (const SweepRun& run : experiment->sweep.runs) {
    bool wanted = false;
    for (const Claim& c : claims) wanted = wanted || labelsMatch(labelsOf(run), c.smoke);
    if (wanted) runs.push_back(run);
  }
  ASSERT_FALSE(runs.empty());
  experiment->sweep.runs = runs;
  SweepOptions so;
  so.jobs = 1;  // ctest runs the experiments side by side
  so.progress = false;
  const SweepResult result = runSweep(experiment->sweep, so);
  ASSERT_EQ(result.failed, 0);
  const std::vector<ClaimRun> finished = experimentRuns(*experiment);
  for (const Claim& c : claims) {
    std::vector<ClaimRun> selected;
    for (const ClaimRun& r : finished)
      if (labelsMatch(r.labels, c.smoke)) selected.push_back(r);
    const ClaimResult r = evaluateClaim(c, selected);
    EXPECT_TRUE(r.problem.empty()) << c.id << ": " << r.problem;
    EXPECT_TRUE(r.holds) << c.id << ": " << c.text << "; " << r.threshold_text << ", measured " << r.measured_text;
  }
  fs::remove_all(o.out_dir);
}

INSTANTIATE_TEST_SUITE_P(Claims, ClaimsSmoke, ::testing::ValuesIn(smokeExperiments()),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string name = p.param;
                           for (char& ch : name)
                             if (ch == '-') ch = '_';
                           return name;
                         });

}  // namespace
}  // namespace quietstep::experiments
