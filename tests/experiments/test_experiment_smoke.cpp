// Smoke runs of every experiment (config/experiments/*.yaml) as `quietstep sweep` runs them: the
// first and the last run of each sweep, 1 s of walking, then the tables. Checks that the
// sweep files load, the runs finish, and their outputs exist and parse.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "quietstep/common/paths.h"
#include "quietstep/experiments/sweep.h"

namespace quietstep::experiments {
namespace {

namespace fs = std::filesystem;

class ExperimentSmoke : public ::testing::TestWithParam<std::string> {};

TEST_P(ExperimentSmoke, FirstAndLastRunsFinishAndTheTablesParse) {
  Sweep sweep = loadSweep(projectPath("config/experiments/" + GetParam()));
  ASSERT_FALSE(sweep.runs.empty());
  if (sweep.runs.size() > 2) sweep.runs = {sweep.runs.front(), sweep.runs.back()};
  for (SweepRun& run : sweep.runs) run.scenario["duration"] = 1.0;
  const fs::path out = fs::temp_directory_path() / ("quietstep_smoke_" + sweep.name);
  fs::remove_all(out);
  sweep.out_dir = out.string();
  SweepOptions options;
  options.progress = false;
  const SweepResult result = runSweep(sweep, options);
  EXPECT_EQ(result.failed, 0);
  EXPECT_EQ(result.ran, static_cast<int>(sweep.runs.size()));
  writeSweepTables(sweep);
  for (const SweepRun& run : sweep.runs) {
    const YAML::Node summary = YAML::LoadFile((out / run.folder / "summary.json").string());
    EXPECT_TRUE(summary["fell"].IsDefined()) << run.folder;
    EXPECT_NEAR(summary["duration_s"].as<double>(), 1.0, 0.05) << run.folder;
    EXPECT_GT(fs::file_size(out / run.folder / "log.csv"), 1000u) << run.folder;
  }
  std::ifstream csv(out / "results.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 1 + static_cast<int>(sweep.runs.size()));
  fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(Experiments, ExperimentSmoke,
                         ::testing::Values("e1-balance.yaml", "e2-noise.yaml", "e3-slippery-turn.yaml",
                                           "e4-terrain.yaml"),
                         [](const auto& param_info) {
                           std::string n = param_info.param.substr(0, param_info.param.find('.'));
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

}  // namespace
}  // namespace quietstep::experiments
