#pragma once
// The experiments as one report (`quietstep report`, `make experiments`): every sweep of the plan
// (config/report.yaml) run into one folder, resumably (a finished run of this build on the same
// scenario is kept), every claim of config/claims.yaml checked on the results (`quietstep claims`),
// and report.json written with what produced them (commit, date, machine, wall times), from which
// tools/report.py regenerates the tables and figures of docs/experiments.md.
#include <string>
#include <vector>

#include "quietstep/experiments/claims.h"
#include "quietstep/experiments/sweep.h"

namespace quietstep::experiments {

struct ReportOptions {
  std::string plan = "config/report.yaml";    // the experiments: id and sweep file
  std::string claims = "config/claims.yaml";
  std::string out_dir = "out/report";         // <out>/<experiment id>/<run>/, claims.json, report.json
  std::vector<std::string> only;              // experiment ids to run ("" = all of the plan)
  int jobs = 2;
  bool force = false;                         // run every run again
  bool run = true;                            // false: use the results there are (missing ones count as missing)
  bool progress = true;
};

struct Experiment {
  std::string id, sweep_file;
  Sweep sweep;  // out_dir set to <out>/<id>
};
// Throws ConfigError naming the file and the entry.
std::vector<Experiment> loadReportPlan(const ReportOptions& options);

struct ExperimentOutcome {
  std::string id;
  SweepResult result;
};
// Runs the experiments named in `ids` (all when empty) and writes their results tables; prints one
// line per experiment.
std::vector<ExperimentOutcome> runExperiments(const ReportOptions& options, const std::vector<Experiment>& plan,
                                              const std::vector<std::string>& ids);

// The runs of an experiment as the claims see them: labels and summary.json (null if unfinished).
std::vector<ClaimRun> experimentRuns(const Experiment& experiment);

struct CheckedClaim {
  Claim claim;
  ClaimResult result;
};
// Evaluates the claims on the results in options.out_dir (running the experiments they need first
// when options.run); writes <out>/claims.json.
std::vector<CheckedClaim> checkClaims(const ReportOptions& options, const std::vector<Experiment>& plan);
// The terminal table: claim, threshold, measured, verdict.
std::string claimsTable(const std::vector<CheckedClaim>& claims);
// 0: every met claim holds; 3: a met claim no longer holds; 1: a claim could not be evaluated.
int claimsExitCode(const std::vector<CheckedClaim>& claims);

// <out>/report.json: commit, date, machine, and each experiment's runs and wall time.
void writeReportInfo(const ReportOptions& options, const std::vector<ExperimentOutcome>& outcomes,
                     double wall_time_s);
// The machine this runs on, e.g. "2-core AMD EPYC 7B13, 23.5 GiB, Debian 12.11, g++ 12.2.0".
std::string machineDescription();

}  // namespace quietstep::experiments
