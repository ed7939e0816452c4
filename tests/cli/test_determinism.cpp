// One scenario, three ways of running it, one result: in process (experiments::runSimulation),
// through `quietstep run --scenario`, and through `quietstep sweep`. Every field of summary.json
// but the compute times is identical, and so is every row of log.csv but its timing columns: the
// lock-step simulation is deterministic whatever runs it.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "quietstep/common/paths.h"
#include "quietstep/experiments/scenario.h"
#include "quietstep/experiments/simulation_run.h"
#include "support/cli.h"

namespace quietstep::experiments {
namespace {

namespace fs = std::filesystem;

// Wall-clock measurements: the only fields allowed to differ between runs.
const std::set<std::string> kTimingKeys = {"wall_time_s",           "mpc_solve_ms_median",
                                           "mpc_solve_ms_p99",      "mpc_solve_time_mean_ms",
                                           "mpc_solve_time_max_ms", "wbc_time_mean_ms"};
const std::set<std::string> kTimingColumns = {"mpc_solve_ms", "wbc_ms"};

// The E1 scenario (the NMPC at 1.2 m/s under the handler's drag with a push 10 s in), shortened.
constexpr double kDuration = 4.0;

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream s(line);
  for (std::string f; std::getline(s, f, ',');) fields.push_back(f);
  return fields;
}

void expectSameSummary(const fs::path& a, const fs::path& b) {
  const YAML::Node x = YAML::LoadFile(a.string()), y = YAML::LoadFile(b.string());
  ASSERT_TRUE(x.IsMap() && y.IsMap());
  EXPECT_EQ(x.size(), y.size());
  for (const auto& kv : x) {
    const std::string key = kv.first.Scalar();
    if (kTimingKeys.count(key)) continue;
    ASSERT_TRUE(y[key]) << key << " missing in " << b;
    EXPECT_EQ(kv.second.Scalar(), y[key].Scalar()) << key << ": " << a << " vs " << b;
  }
}

void expectSameLog(const fs::path& a, const fs::path& b) {
  std::ifstream x(a), y(b);
  std::string lx, ly;
  ASSERT_TRUE(std::getline(x, lx) && std::getline(y, ly));
  ASSERT_EQ(lx, ly) << "headers differ";
  const std::vector<std::string> header = splitCsv(lx);
  long rows = 0;
  while (std::getline(x, lx)) {
    ASSERT_TRUE(std::getline(y, ly)) << b << " has fewer rows";
    const std::vector<std::string> fx = splitCsv(lx), fy = splitCsv(ly);
    ASSERT_EQ(fx.size(), fy.size());
    for (size_t i = 0; i < fx.size(); ++i) {
      if (kTimingColumns.count(header[i]) == 0) {
        ASSERT_EQ(fx[i], fy[i]) << "row " << rows << ", " << header[i];
      }
    }
    ++rows;
  }
  EXPECT_FALSE(std::getline(y, ly)) << b << " has more rows";
  EXPECT_GT(rows, 1000);
}

TEST(Determinism, InProcessCommandLineAndSweepGiveTheSameRun) {
  const fs::path root = fs::temp_directory_path() / ("quietstep_determinism_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  const std::string scenario = projectPath("config/scenarios/e1-balance.yaml");

  sim::RunOptions in_process = loadScenario(scenario);
  in_process.duration = kDuration;
  in_process.output_dir = (root / "in-process").string();
  const RunSummary summary = runSimulation(in_process);
  ASSERT_FALSE(summary.fell) << summary.failure_reason;

  const test::CliResult run =
      test::runCli("run --scenario " + scenario + " --duration 4 --out " + (root / "cli").string());
  ASSERT_EQ(run.status, 0) << run.out;

  std::ofstream(root / "sweep.yaml") << "name: determinism\nbase: " << scenario
                                     << "\nout: " << (root / "sweep").string() << "\nmatrix:\n  duration: [4]\n";
  const test::CliResult sweep = test::runCli("sweep " + (root / "sweep.yaml").string() + " --jobs 1");
  ASSERT_EQ(sweep.status, 0) << sweep.out;

  const fs::path swept = root / "sweep" / "duration=4";
  for (const fs::path& other : {root / "cli", swept}) {
    expectSameSummary(root / "in-process" / "summary.json", other / "summary.json");
    expectSameLog(root / "in-process" / "log.csv", other / "log.csv");
  }
  fs::remove_all(root);
}

}  // namespace
}  // namespace quietstep::experiments
