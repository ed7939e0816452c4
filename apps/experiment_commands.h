#pragma once
// The experiment subcommands of the quietstep CLI (docs/experiments.md):
//   quietstep sweep FILE    a matrix of scenarios in parallel (config/experiments/)
//   quietstep claims        the claims of config/claims.yaml checked on the report's results
//   quietstep report        every experiment, the claims, and the tables and figures of the docs
// main() adds them before parsing and runs them after.
#include <memory>

namespace CLI {
class App;
}

namespace quietstep::apps {

struct ExperimentCommands;

std::shared_ptr<ExperimentCommands> addExperimentCommands(CLI::App& app);
// If one of them was parsed, runs it and returns true with its exit code in `exit_code`: sweep 1
// when a run failed to run; claims and report 1 when a met claim does not hold or a claim could not
// be evaluated. Throws std::exception with one clear line on bad options or files.
bool runExperimentCommands(const ExperimentCommands& commands, int& exit_code);

}  // namespace quietstep::apps
