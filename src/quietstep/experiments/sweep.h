#pragma once
// Sweeps (config/experiments/*.yaml): a matrix of scenario variants run in parallel, each in
// its own folder with its resolved scenario.yaml, log.csv, summary.json and run.log (what
// `quietstep run` would print), plus a combined results.csv and results.md. Each run is a forked
// child process of the sweep that loads its scenario.yaml and runs it through the library
// (runScenario, exactly as `quietstep run --scenario FILE --out DIR`): a crash or a leak stays in
// its run. A run's folder appears only when the run finished (it is written under NAME.tmp and
// renamed), so an interrupted sweep loses no finished run and a re-run skips them, unless the code
// (the commit) or the run's scenario changed since.
//
//   name: e1-balance
//   base: config/scenarios/e1-balance.yaml   # the scenario every run starts from
//   out: out/e1                               # default out/sweeps/<name>
//   columns: [max_abs_roll_rad, fell]         # summary keys for results.md (default: a standard set)
//   matrix:                                   # the cross product of the axes
//     controller: [cmpc-fixed, cmpc-fast, nmpc]          # a scalar sets the key of the axis' name
//     swing:                                             # a mapping sets dotted keys; label names it
//       - {label: "0.25", controller_overrides.gait.swing_time: 0.25, controller_overrides.mpc.dt: 0.025}
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "quietstep/sim/run_options.h"

namespace quietstep::experiments {

struct SweepRun {
  std::string folder;                                       // e.g. "controller=nmpc,swing=0.25"
  std::vector<std::pair<std::string, std::string>> labels;  // axis -> value label
  YAML::Node scenario;                                      // the resolved scenario

  // Copies are deep. Assigning one YAML::Node to another writes through to the node it refers to
  // (yaml-cpp has no rebinding assignment, only reset()), so with the implicit operations a plain
  // `runs = other_runs` made runs overwrite each other's scenarios.
  SweepRun() = default;
  SweepRun(const SweepRun& other) : folder(other.folder), labels(other.labels), scenario(YAML::Clone(other.scenario)) {}
  SweepRun& operator=(const SweepRun& other) {
    folder = other.folder;
    labels = other.labels;
    scenario.reset(YAML::Clone(other.scenario));
    return *this;
  }
};

struct Sweep {
  std::string name;
  std::string out_dir;
  std::vector<std::string> axes;
  std::vector<std::string> columns;
  std::vector<SweepRun> runs;
};

// Loads and expands a sweep; every run's scenario is validated before anything runs.
// Throws ConfigError naming the file and the key.
Sweep loadSweep(const std::string& path);

// One run into its output folder: the summary printed on stdout, summary.json and log.csv written;
// returns the exit code of `quietstep run`: 0 walked, 2 the robot fell (errors throw).
int runScenario(const sim::RunOptions& run);

struct SweepOptions {
  int jobs = 2;          // runs in parallel
  bool progress = true;  // a progress bar on stderr when it is a terminal
  // Run every run again. Otherwise a finished run is kept when this build ran it (the commit in its
  // summary.json is this binary's, common/build_info.h) on the same scenario.yaml.
  bool force = false;
  // What each child process runs (tests replace it); by default runScenario.
  std::function<int(const sim::RunOptions&)> run = runScenario;
};
struct SweepResult {
  int ran = 0, skipped = 0, failed = 0;  // failed: the run itself errored (not "the robot fell")
  double wall_time_s = 0.0;
};
SweepResult runSweep(const Sweep& sweep, const SweepOptions& options);

// Reads every finished run's summary.json and writes results.csv and results.md.
void writeSweepTables(const Sweep& sweep);

}  // namespace quietstep::experiments
