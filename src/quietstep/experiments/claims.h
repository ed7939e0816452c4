#pragma once
// Claims as data (config/claims.yaml): each claim of the paper and each goal of the project is a
// metric of an experiment's runs (a summary.json field), a comparison and a threshold. A claim is
// `met` (it holds today: `quietstep claims` fails when it does not) or `open` (not reached yet: it
// stays in the file with its measured value, never removed or loosened).
//
//   - id: e1-nmpc-roll-below-half-cmpc-fixed
//     source: paper          # paper | goal (an issue's) | guard (a measured floor against regressions)
//     claim: "At every swing time the NMPC's peak roll is under half the fixed-rate convex MPC's"
//     experiment: e1         # an experiment of config/report.yaml
//     where: {swing: ["0.25", "0.30"]}  # the runs it is about: a label, or a list of labels, per axis
//     check: ratio           # all | count | difference | ratio
//     metric: max_abs_roll_rad
//     group_by: [swing]      # difference, ratio: one comparison per value of these axes
//     a: {controller: nmpc}  # ... of run a against run b of the group
//     b: {controller: cmpc-fixed}
//     op: "<="               # <, <=, >, >=, ==
//     threshold: 0.5
//     status: met
//
// all: every run that matches `where` satisfies `metric op threshold` (measured: the worst value).
// count: the share of those runs that satisfy it is at least `at_least` (measured: the share).
// difference / ratio: in every group, metric(a) - metric(b) (or /) satisfies `op threshold`
// (measured: the worst). A boolean metric (fell) counts as 1 (true) or 0.
#include <map>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace quietstep::experiments {

using Labels = std::map<std::string, std::string>;  // axis -> value label
// True when `run` has every axis of `wanted` with its label (an empty `wanted` matches every run).
bool labelsMatch(const Labels& run, const Labels& wanted);
// A claim's `where`: axis -> the labels it may have (`force: ["100", "200"]`, or one label).
using LabelChoices = std::map<std::string, std::vector<std::string>>;
bool labelsMatch(const Labels& run, const LabelChoices& wanted);

struct Claim {
  std::string id, source, text, experiment, check, metric;
  LabelChoices where;
  Labels a, b;
  std::vector<std::string> group_by;
  std::string op;
  double threshold = 0.0;
  double at_least = 1.0;  // count: the share of runs that must satisfy the comparison
  std::string status;     // met | open
  Labels smoke;           // the runs a quick check (CI) evaluates it on; empty: no quick check
};

// Throws ConfigError naming the file and the claim on a bad entry.
std::vector<Claim> loadClaims(const std::string& path);

// One run of an experiment: its axis labels and its summary.json (not a mapping when it has not finished).
struct ClaimRun {
  Labels labels;
  YAML::Node summary;
};

struct ClaimResult {
  bool holds = false;       // the comparison is satisfied
  double measured = 0.0;    // see the header comment
  std::string measured_text, threshold_text;
  int runs = 0;             // the runs it was evaluated on
  std::string problem;      // why it could not be evaluated ("" when it was)
};
ClaimResult evaluateClaim(const Claim& claim, const std::vector<ClaimRun>& runs);

// "met", "FAILED" (a met claim that does not hold), "open", "open: now holds" (update the file).
std::string verdict(const Claim& claim, const ClaimResult& result);
bool isRegression(const Claim& claim, const ClaimResult& result);

}  // namespace quietstep::experiments
