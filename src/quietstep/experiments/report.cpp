#include "quietstep/experiments/report.h"

#include <sys/utsname.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "quietstep/common/atomic_file.h"
#include "quietstep/common/build_info.h"
#include "quietstep/common/config_reader.h"
#include "quietstep/common/json.h"
#include "quietstep/common/paths.h"
#include "quietstep/common/text_format.h"

namespace quietstep::experiments {

namespace fs = std::filesystem;

namespace {

bool wanted(const std::vector<std::string>& ids, const std::string& id) {
  if (ids.empty()) return true;
  for (const std::string& i : ids)
    if (i == id) return true;
  return false;
}

// The first line of a file that starts with `key`, the rest of it after the separator.
std::string field(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key, 0) != 0) continue;
    const std::size_t colon = line.find(':');
    std::string value = colon == std::string::npos ? line.substr(key.size()) : line.substr(colon + 1);
    value.erase(0, value.find_first_not_of(" \t="));
    return value;
  }
  return "";
}

std::string today() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d", std::gmtime(&now));
  return text;
}

}  // namespace

std::vector<Experiment> loadReportPlan(const ReportOptions& options) {
  const std::string path = projectPath(options.plan);
  const YAML::Node root = loadYamlFile(path);
  if (!root.IsMap() || !root["experiments"] || !root["experiments"].IsSequence())
    throw ConfigError("report plan " + path + ": expected a mapping with a list 'experiments'");
  std::vector<Experiment> plan;
  std::set<std::string> ids;
  for (size_t i = 0; i < root["experiments"].size(); ++i) {
    ConfigReader r(root["experiments"][i], "experiments[" + std::to_string(i) + "]");
    Experiment e;
    r.read("id", e.id, {});
    r.read("sweep", e.sweep_file, {});
    r.rejectUnknownKeys();
    if (e.id.empty() || e.sweep_file.empty())
      throw ConfigError("report plan " + path + ": experiments[" + std::to_string(i) + "] needs an id and a sweep");
    if (!ids.insert(e.id).second) throw ConfigError("report plan " + path + ": the id '" + e.id + "' is used twice");
    e.sweep = loadSweep(projectPath(e.sweep_file));
    e.sweep.out_dir = (fs::path(options.out_dir) / e.id).string();
    plan.push_back(std::move(e));
  }
  for (const std::string& id : options.only)
    if (!ids.count(id)) throw ConfigError("report: no experiment '" + id + "' in " + path);
  return plan;
}

std::vector<ExperimentOutcome> runExperiments(const ReportOptions& options, const std::vector<Experiment>& plan,
                                              const std::vector<std::string>& ids) {
  std::vector<ExperimentOutcome> outcomes;
  for (const Experiment& e : plan) {
    if (!wanted(ids, e.id)) continue;
    SweepOptions so;
    so.jobs = options.jobs;
    so.force = options.force;
    so.progress = options.progress;
    std::printf("  %-12s %zu runs (%s) ...\n", e.id.c_str(), e.sweep.runs.size(), e.sweep_file.c_str());
    std::fflush(stdout);
    const SweepResult r = runSweep(e.sweep, so);
    writeSweepTables(e.sweep);
    std::printf("  %-12s %d ran, %d kept, %d failed to run; %.0f s\n", e.id.c_str(), r.ran, r.skipped, r.failed,
                r.wall_time_s);
    std::fflush(stdout);
    outcomes.push_back({e.id, r});
  }
  return outcomes;
}

std::vector<ClaimRun> experimentRuns(const Experiment& e) {
  std::vector<ClaimRun> runs;
  const fs::path out = projectPath(e.sweep.out_dir);
  for (const SweepRun& run : e.sweep.runs) {
    ClaimRun c;
    for (const auto& [axis, label] : run.labels) c.labels[axis] = label;
    const fs::path summary = out / run.folder / "summary.json";
    if (fs::exists(summary)) c.summary = YAML::LoadFile(summary.string());  // JSON is YAML
    runs.push_back(c);
  }
  return runs;
}

std::vector<CheckedClaim> checkClaims(const ReportOptions& options, const std::vector<Experiment>& plan) {
  std::vector<CheckedClaim> checked;
  std::vector<std::string> needed;
  for (const Claim& c : loadClaims(projectPath(options.claims))) {
    if (!wanted(options.only, c.experiment)) continue;
    checked.push_back({c, {}});
    needed.push_back(c.experiment);
  }
  if (options.run && !needed.empty()) runExperiments(options, plan, needed);
  for (CheckedClaim& c : checked) {
    const Experiment* e = nullptr;
    for (const Experiment& x : plan)
      if (x.id == c.claim.experiment) e = &x;
    if (e == nullptr) {
      c.result.problem = "no experiment '" + c.claim.experiment + "' in the report plan";
      c.result.measured_text = "n/a";
      continue;
    }
    c.result = evaluateClaim(c.claim, experimentRuns(*e));
  }
  AtomicFile file(projectPath((fs::path(options.out_dir) / "claims.json").string()), "the claims' verdicts");
  std::ofstream& json = file.stream();
  json << "{\"commit\": " << jsonString(buildCommit()) << ", \"claims\": [\n";
  for (size_t i = 0; i < checked.size(); ++i) {
    const CheckedClaim& c = checked[i];
    json << "  {\"id\": " << jsonString(c.claim.id) << ", \"source\": " << jsonString(c.claim.source)
         << ", \"claim\": " << jsonString(c.claim.text) << ", \"experiment\": " << jsonString(c.claim.experiment)
         << ", \"status\": " << jsonString(c.claim.status) << ", \"threshold\": " << jsonString(c.result.threshold_text)
         << ", \"measured\": " << jsonString(c.result.measured_text) << ", \"holds\": " << (c.result.holds ? "true" : "false")
         << ", \"runs\": " << c.result.runs << ", \"verdict\": "
         << jsonString(c.result.problem.empty() ? verdict(c.claim, c.result) : "not evaluated: " + c.result.problem)
         << "}" << (i + 1 < checked.size() ? "," : "") << "\n";
  }
  json << "]}\n";
  file.commit();
  return checked;
}

std::string claimsTable(const std::vector<CheckedClaim>& claims) {
  std::string t = strprintf("%-48s %-7s %-42s %-28s %s\n", "claim", "status", "threshold", "measured", "verdict");
  for (const CheckedClaim& c : claims) {
    const std::string v = c.result.problem.empty() ? verdict(c.claim, c.result) : "NOT EVALUATED: " + c.result.problem;
    t += strprintf("%-48s %-7s %-42s %-28s %s\n", c.claim.id.c_str(), c.claim.status.c_str(),
                   c.result.threshold_text.c_str(), c.result.measured_text.c_str(), v.c_str());
  }
  return t;
}

int claimsExitCode(const std::vector<CheckedClaim>& claims) {
  bool regressed = false;
  for (const CheckedClaim& c : claims) {
    if (!c.result.problem.empty()) return 1;
    regressed = regressed || isRegression(c.claim, c.result);
  }
  return regressed ? 3 : 0;
}

std::string machineDescription() {
  const long cores = ::sysconf(_SC_NPROCESSORS_ONLN);
  std::string cpu = field("/proc/cpuinfo", "model name");
  const std::string mem_kb = field("/proc/meminfo", "MemTotal");
  std::string debian;
  std::ifstream(std::string("/etc/debian_version")) >> debian;
  const double gib = mem_kb.empty() ? 0.0 : std::stod(mem_kb) / (1024.0 * 1024.0);
  utsname u{};
  ::uname(&u);
  return strprintf("%ld-core %s, %.1f GiB, Debian %s, Linux %s, g++ %s", cores, cpu.empty() ? u.machine : cpu.c_str(),
                   gib, debian.empty() ? "?" : debian.c_str(), u.release, __VERSION__);
}

void writeReportInfo(const ReportOptions& options, const std::vector<ExperimentOutcome>& outcomes,
                     double wall_time_s) {
  AtomicFile file(projectPath((fs::path(options.out_dir) / "report.json").string()), "the report's record");
  std::ofstream& json = file.stream();
  json << "{\n  \"commit\": " << jsonString(buildCommit()) << ",\n  \"date\": " << jsonString(today())
       << ",\n  \"machine\": " << jsonString(machineDescription()) << ",\n  \"jobs\": " << options.jobs
       << ",\n  \"wall_time_s\": " << jsonNumber(wall_time_s, 6) << ",\n  \"experiments\": [";
  for (size_t i = 0; i < outcomes.size(); ++i) {
    const ExperimentOutcome& o = outcomes[i];
    json << (i ? ", " : "") << "{\"id\": " << jsonString(o.id) << ", \"ran\": " << o.result.ran
         << ", \"kept\": " << o.result.skipped << ", \"failed\": " << o.result.failed
         << ", \"wall_time_s\": " << jsonNumber(o.result.wall_time_s, 6) << "}";
  }
  json << "]\n}\n";
  file.commit();
}

}  // namespace quietstep::experiments
