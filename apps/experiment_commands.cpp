// `quietstep sweep`, `quietstep claims` and `quietstep report`: their options and what they print.
// The work is in experiments/sweep.h and experiments/report.h; the tables and figures of the docs
// are written by tools/report.py from the report's folder.
#include "experiment_commands.h"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "quietstep/common/build_info.h"
#include "quietstep/common/paths.h"
#include "quietstep/experiments/report.h"
#include "quietstep/experiments/sweep.h"

namespace quietstep::apps {

struct ExperimentCommands {
  CLI::App* sweep = nullptr;
  CLI::App* claims = nullptr;
  CLI::App* report = nullptr;
  std::string sweep_file;
  experiments::ReportOptions report_options;
  std::string only;  // comma-separated experiment ids
  bool no_run = false, no_docs = false, force_sweep = false;
  int sweep_jobs = 2;
  std::string docs = "docs/experiments.md", figures = "docs/figures", bench_dir;
};

namespace {

std::vector<std::string> splitIds(const std::string& text) {
  std::vector<std::string> ids;
  std::string id;
  for (char c : text + ",") {
    if (c != ',') {
      id += c;
    } else if (!id.empty()) {
      ids.push_back(id);
      id.clear();
    }
  }
  return ids;
}

void checkJobs(int jobs, const char* command) {
  if (jobs < 1 || jobs > 64) throw std::runtime_error(std::string(command) + ": --jobs must be in [1, 64]");
}

int runSweepCommand(const ExperimentCommands& c) {
  checkJobs(c.sweep_jobs, "sweep");
  const experiments::Sweep sweep = experiments::loadSweep(projectPath(c.sweep_file));
  std::printf("quietstep sweep %s: %zu runs, %d in parallel, into %s\n", sweep.name.c_str(), sweep.runs.size(),
              c.sweep_jobs, projectPath(sweep.out_dir).c_str());
  experiments::SweepOptions so;
  so.jobs = c.sweep_jobs;
  so.force = c.force_sweep;
  const experiments::SweepResult r = experiments::runSweep(sweep, so);
  experiments::writeSweepTables(sweep);
  std::printf("  %d ran, %d already done at this commit, %d failed to run; %.1f s wall time\n", r.ran, r.skipped,
              r.failed, r.wall_time_s);
  std::printf("  written %s/results.csv, results.md\n", projectPath(sweep.out_dir).c_str());
  return r.failed > 0 ? 1 : 0;
}

int runClaimsCommand(const ExperimentCommands& c) {
  experiments::ReportOptions o = c.report_options;
  checkJobs(o.jobs, "claims");
  o.only = splitIds(c.only);
  o.run = !c.no_run;
  const std::vector<experiments::Experiment> plan = experiments::loadReportPlan(o);
  std::printf("quietstep claims: %s on the results in %s (commit %s)\n", o.claims.c_str(), o.out_dir.c_str(),
              buildCommit());
  const std::vector<experiments::CheckedClaim> claims = experiments::checkClaims(o, plan);
  std::fputs(experiments::claimsTable(claims).c_str(), stdout);
  std::printf("  written %s/claims.json\n", o.out_dir.c_str());
  return experiments::claimsExitCode(claims);
}

// tools/report.py regenerates the figures and the generated blocks of the docs from the report.
int runDocs(const ExperimentCommands& c) {
  const std::string python = "/usr/bin/python3";
  if (!std::filesystem::exists(python)) {
    std::printf("  docs not written: %s is missing (scripts/setup-deps.sh installs it)\n", python.c_str());
    return 1;
  }
  std::string command = python + " " + projectPath("tools/report.py") + " --report " + projectPath(c.report_options.out_dir) +
                        " --docs " + projectPath(c.docs) + " --figures " + projectPath(c.figures);
  if (!c.bench_dir.empty()) command += " --bench " + c.bench_dir;
  std::printf("  %s\n", command.c_str());
  std::fflush(stdout);
  return std::system(command.c_str()) == 0 ? 0 : 1;
}

int runReportCommand(const ExperimentCommands& c) {
  const auto start = std::chrono::steady_clock::now();
  experiments::ReportOptions o = c.report_options;
  checkJobs(o.jobs, "report");
  o.only = splitIds(c.only);
  const std::vector<experiments::Experiment> plan = experiments::loadReportPlan(o);
  std::printf("quietstep report: %zu experiments into %s, %d runs in parallel (commit %s)\n", plan.size(),
              o.out_dir.c_str(), o.jobs, buildCommit());
  const std::vector<experiments::ExperimentOutcome> outcomes = experiments::runExperiments(o, plan, o.only);
  o.run = false;  // every experiment has run
  const std::vector<experiments::CheckedClaim> claims = experiments::checkClaims(o, plan);
  std::fputs(experiments::claimsTable(claims).c_str(), stdout);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  experiments::writeReportInfo(o, outcomes, wall);
  std::printf("  %.0f s wall time; written %s/report.json, claims.json\n", wall, o.out_dir.c_str());
  int code = experiments::claimsExitCode(claims);
  for (const auto& e : outcomes) code = e.result.failed > 0 ? 1 : code;
  if (!c.no_docs && runDocs(c) != 0) code = 1;
  return code;
}

}  // namespace

std::shared_ptr<ExperimentCommands> addExperimentCommands(CLI::App& app) {
  auto c = std::make_shared<ExperimentCommands>();
  c->sweep = app.add_subcommand("sweep", "Run a matrix of scenarios in parallel (config/experiments/)");
  c->sweep->add_option("file", c->sweep_file, "Sweep YAML")->required();
  c->sweep->add_option("--jobs", c->sweep_jobs, "Runs in parallel")->capture_default_str();
  c->sweep->add_flag("--force", c->force_sweep, "Run every run again (default: keep runs this build finished)");

  experiments::ReportOptions& o = c->report_options;
  c->claims = app.add_subcommand("claims", "Check the claims of config/claims.yaml on the report's results "
                                           "(runs the experiments they need first). Exit status 0: every met claim holds; 3: "
                                           "one no longer holds; 1: a claim could not be evaluated");
  c->claims->add_option("--claims", o.claims, "Claims YAML")->capture_default_str();
  c->claims->add_option("--out", o.out_dir, "The report's folder")->capture_default_str();
  c->claims->add_option("--only", c->only, "Only the claims of these experiments (comma-separated ids)");
  c->claims->add_option("--jobs", o.jobs, "Runs in parallel")->capture_default_str();
  c->claims->add_flag("--no-run", c->no_run, "Use the results there are; run nothing");

  c->report = app.add_subcommand("report", "Run every experiment of config/report.yaml, check the claims, and "
                                           "regenerate the tables and figures of docs/experiments.md");
  c->report->add_option("--out", o.out_dir, "Output folder (resumable: runs this build finished are kept)")
      ->capture_default_str();
  c->report->add_option("--plan", o.plan, "The experiments")->capture_default_str();
  c->report->add_option("--claims", o.claims, "Claims YAML")->capture_default_str();
  c->report->add_option("--only", c->only, "Only these experiments (comma-separated ids)");
  c->report->add_option("--jobs", o.jobs, "Runs in parallel")->capture_default_str();
  c->report->add_flag("--force", o.force, "Run every run again");
  c->report->add_option("--docs", c->docs, "The document whose generated blocks are rewritten")->capture_default_str();
  c->report->add_option("--figures", c->figures, "Where the figures go")->capture_default_str();
  c->report->add_option("--bench", c->bench_dir, "Also run the benchmark programs in this folder (make bench)");
  c->report->add_flag("--no-docs", c->no_docs, "Do not touch the docs or figures");
  return c;
}

bool runExperimentCommands(const ExperimentCommands& c, int& exit_code) {
  if (c.sweep->parsed()) exit_code = runSweepCommand(c);
  else if (c.claims->parsed()) exit_code = runClaimsCommand(c);
  else if (c.report->parsed()) exit_code = runReportCommand(c);
  else return false;
  return true;
}

}  // namespace quietstep::apps
