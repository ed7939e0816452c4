#include "quietstep/experiments/sweep.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "quietstep/common/atomic_file.h"
#include "quietstep/common/build_info.h"
#include "quietstep/common/config_reader.h"
#include "quietstep/common/paths.h"
#include "quietstep/experiments/run_summary.h"
#include "quietstep/experiments/scenario.h"
#include "quietstep/experiments/simulation_run.h"

namespace quietstep::experiments {

namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kDefaultColumns = {"fell",
                                                  "failure_time_s",
                                                  "mean_forward_speed_mps",
                                                  "rms_roll_rate_radps",
                                                  "rms_pitch_rate_radps",
                                                  "max_abs_roll_rad",
                                                  "max_abs_pitch_rad",
                                                  "mpc_updates_per_s",
                                                  "mpc_solve_ms_median",
                                                  "mpc_failures"};

struct AxisValue {
  std::string label;
  std::vector<std::pair<std::string, YAML::Node>> settings;  // dotted key -> value
};

// Sets `value` at a dotted path ("controller_overrides.gait.swing_time"), creating mappings.
void setPath(YAML::Node root, const std::string& dotted, const YAML::Node& value) {
  std::vector<std::string> keys;
  std::stringstream ss(dotted);
  for (std::string k; std::getline(ss, k, '.');) keys.push_back(k);
  std::vector<YAML::Node> chain{root};
  for (size_t i = 0; i + 1 < keys.size(); ++i) {
    YAML::Node next = chain.back()[keys[i]];
    if (!next.IsMap()) next = YAML::Node(YAML::NodeType::Map);
    chain.push_back(next);
  }
  chain.back()[keys.back()] = YAML::Clone(value);
  for (size_t i = chain.size() - 1; i > 0; --i) chain[i - 1][keys[i - 1]] = chain[i];
}

std::vector<AxisValue> readAxis(const std::string& axis, const YAML::Node& values, const std::string& where) {
  if (!values.IsSequence() || values.size() == 0)
    throw ConfigError(where + "matrix." + axis + " must be a non-empty list");
  std::vector<AxisValue> out;
  for (const YAML::Node& v : values) {
    AxisValue a;
    if (v.IsScalar()) {
      a.label = v.Scalar();
      a.settings.emplace_back(axis, v);
    } else if (v.IsMap()) {
      for (const auto& kv : v) {
        const std::string key = kv.first.Scalar();
        if (key == "label")
          a.label = kv.second.Scalar();
        else
          a.settings.emplace_back(key, kv.second);
      }
      if (a.label.empty()) throw ConfigError(where + "matrix." + axis + ": a mapping value needs a label");
    } else {
      throw ConfigError(where + "matrix." + axis + ": values must be scalars or mappings");
    }
    out.push_back(a);
  }
  return out;
}

std::string folderName(const std::vector<std::pair<std::string, std::string>>& labels) {
  std::string name;
  for (const auto& [axis, label] : labels) name += (name.empty() ? "" : ",") + axis + "=" + label;
  for (char& c : name)
    if (c == '/' || c == ' ') c = '_';
  return name.empty() ? "run" : name;
}

// The cross product of the axes, in file order (the first axis varies slowest).
void expand(Sweep& sweep, const YAML::Node& base, const std::vector<std::vector<AxisValue>>& axes,
            const std::string& where) {
  std::vector<size_t> index(axes.size(), 0);
  while (true) {
    SweepRun run;
    run.scenario = YAML::Clone(base);
    for (size_t a = 0; a < axes.size(); ++a) {
      const AxisValue& v = axes[a][index[a]];
      run.labels.emplace_back(sweep.axes[a], v.label);
      for (const auto& [key, value] : v.settings) setPath(run.scenario, key, value);
    }
    run.folder = folderName(run.labels);
    scenarioFromYaml(run.scenario, where + run.folder);  // validate now, not mid-sweep
    sweep.runs.push_back(run);
    size_t a = axes.size();
    while (a > 0 && ++index[a - 1] == axes[a - 1].size()) index[--a] = 0;
    if (a == 0) break;
  }
}

}  // namespace

Sweep loadSweep(const std::string& path) {
  const std::string where = "sweep " + path + ": ";
  const YAML::Node root = loadYamlFile(path);
  if (!root.IsMap()) throw ConfigError(where + "expected a YAML mapping");
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (key != "name" && key != "base" && key != "out" && key != "matrix" && key != "columns")
      throw ConfigError(where + "unknown key '" + key + "' (expected name, base, out, columns, matrix)");
  }
  Sweep sweep;
  sweep.name = root["name"] ? root["name"].Scalar() : fs::path(path).stem().string();
  sweep.out_dir = root["out"] ? root["out"].Scalar() : "out/sweeps/" + sweep.name;
  if (!root["base"]) throw ConfigError(where + "needs 'base': the scenario file every run starts from");
  const YAML::Node base = loadYamlFile(projectPath(root["base"].Scalar()));
  sweep.columns = kDefaultColumns;
  if (root["columns"]) sweep.columns = root["columns"].as<std::vector<std::string>>();
  std::vector<std::vector<AxisValue>> axes;
  if (root["matrix"]) {
    if (!root["matrix"].IsMap()) throw ConfigError(where + "matrix must be a mapping of axis name -> values");
    for (const auto& kv : root["matrix"]) {
      sweep.axes.push_back(kv.first.Scalar());
      axes.push_back(readAxis(kv.first.Scalar(), kv.second, where));
    }
  }
  expand(sweep, base, axes, where);
  return sweep;
}

namespace {

struct Child {
  pid_t pid = -1;
  size_t run = 0;
};

// The child's side: stdout and stderr into DIR/run.log, the scenario from DIR/scenario.yaml, the
// outputs into DIR; the exit code as `quietstep run` gives it (1: an error, its line in run.log).
[[noreturn]] void runChild(const SweepOptions& options, const fs::path& dir) {
  int code = 1;
  const int log = ::open((dir / "run.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (log >= 0) {
    ::dup2(log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    ::close(log);
  }
  try {
    sim::RunOptions run = loadScenario((dir / "scenario.yaml").string());
    run.output_dir = dir.string();
    code = options.run(run);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "quietstep: error: %s\n", e.what());
  }
  std::fflush(stdout);
  std::fflush(stderr);
  ::_exit(code);
}

std::string scenarioText(const SweepRun& run) { return YAML::Dump(run.scenario) + "\n"; }

// A finished run is kept only when this build ran it (its summary's commit is this binary's) on the
// scenario the sweep now expands to; anything else runs again.
bool finishedHere(const fs::path& dir, const SweepRun& run) {
  if (!fs::exists(dir / "summary.json") || !fs::exists(dir / "scenario.yaml")) return false;
  try {
    const YAML::Node summary = YAML::LoadFile((dir / "summary.json").string());
    if (!summary["commit"] || summary["commit"].Scalar() != buildCommit()) return false;
  } catch (const YAML::Exception&) {
    return false;
  }
  std::ifstream in(dir / "scenario.yaml");
  std::stringstream text;
  text << in.rdbuf();
  return text.str() == scenarioText(run);
}

pid_t startRun(const SweepOptions& options, const fs::path& dir) {
  std::fflush(stdout);  // the child must not write the parent's buffered output again
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("sweep: cannot start a run (fork failed)");
  if (pid == 0) runChild(options, dir);
  return pid;
}

void drawProgress(const Sweep& sweep, int done, int total, int failed, double elapsed, bool tty) {
  if (!tty) return;
  const int width = 30;
  const int filled = total > 0 ? width * done / total : width;
  const double eta = done > 0 ? elapsed / done * (total - done) : 0.0;
  std::fprintf(stderr, "\r%s [%s%s] %d/%d%s  %.0f s, ~%.0f s left ", sweep.name.c_str(),
               std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), done, total,
               failed > 0 ? (" (" + std::to_string(failed) + " errors)").c_str() : "", elapsed, eta);
  std::fflush(stderr);
}

}  // namespace

int runScenario(const sim::RunOptions& run) {
  const RunSummary summary = runSimulation(run);
  std::fputs(summaryText(summary, run.output_dir).c_str(), stdout);
  if (!run.video_path.empty()) std::printf("  written           %s (video)\n", run.video_path.c_str());
  if (!run.audio_path.empty())
    std::printf("  written           %s (a sonification of the simulation, not a recording)\n", run.audio_path.c_str());
  return summary.fell ? 2 : 0;
}

SweepResult runSweep(const Sweep& sweep, const SweepOptions& options) {
  if (options.jobs < 1 || options.jobs > 64) throw std::runtime_error("sweep: --jobs must be in [1, 64]");
  const fs::path out = projectPath(sweep.out_dir);
  fs::create_directories(out);
  const auto start = std::chrono::steady_clock::now();
  const bool tty = options.progress && isatty(STDERR_FILENO);
  SweepResult result;
  std::vector<size_t> todo;
  for (size_t i = 0; i < sweep.runs.size(); ++i) {
    if (!options.force && finishedHere(out / sweep.runs[i].folder, sweep.runs[i]))
      ++result.skipped;
    else
      todo.push_back(i);
  }
  const int total = static_cast<int>(sweep.runs.size());
  std::vector<Child> running;
  size_t next = 0;
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  drawProgress(sweep, result.skipped, total, 0, 0.0, tty);
  while (next < todo.size() || !running.empty()) {
    while (next < todo.size() && static_cast<int>(running.size()) < options.jobs) {
      const SweepRun& run = sweep.runs[todo[next]];
      const fs::path tmp = out / (run.folder + ".tmp");
      fs::remove_all(tmp);  // a run interrupted last time
      fs::create_directories(tmp);
      AtomicFile scenario((tmp / "scenario.yaml").string(), "the run's scenario");
      scenario.stream() << scenarioText(run);
      scenario.commit();
      running.push_back({startRun(options, tmp), todo[next]});
      ++next;
    }
    int status = 0;
    const pid_t pid = wait(&status);
    if (pid < 0) break;
    for (auto it = running.begin(); it != running.end(); ++it) {
      if (it->pid != pid) continue;
      const SweepRun& run = sweep.runs[it->run];
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      // 0: walked, 2: the robot fell (a result); anything else: the run itself failed.
      if (code == 0 || code == 2) {
        fs::remove_all(out / run.folder);
        fs::rename(out / (run.folder + ".tmp"), out / run.folder);
        ++result.ran;
      } else {
        ++result.failed;
        std::fprintf(stderr, "\nsweep: run %s failed (exit %d); see %s\n", run.folder.c_str(), code,
                     (out / (run.folder + ".tmp") / "run.log").c_str());
      }
      running.erase(it);
      break;
    }
    drawProgress(sweep, result.skipped + result.ran + result.failed, total, result.failed, elapsed(), tty);
  }
  if (tty) std::fprintf(stderr, "\n");
  result.wall_time_s = elapsed();
  return result;
}

void writeSweepTables(const Sweep& sweep) {
  const fs::path out = projectPath(sweep.out_dir);
  std::vector<std::pair<const SweepRun*, YAML::Node>> rows;
  std::vector<std::string> keys;  // every summary key, in the first summary's order
  for (const SweepRun& run : sweep.runs) {
    const fs::path summary = out / run.folder / "summary.json";
    if (!fs::exists(summary)) continue;
    const YAML::Node s = YAML::LoadFile(summary.string());  // JSON is YAML
    if (keys.empty())
      for (const auto& kv : s) keys.push_back(kv.first.Scalar());
    rows.emplace_back(&run, s);
  }
  AtomicFile csv_file((out / "results.csv").string(), "the sweep's results");
  AtomicFile md_file((out / "results.md").string(), "the sweep's results");
  std::ofstream &csv = csv_file.stream(), &md = md_file.stream();
  auto value = [](const YAML::Node& s, const std::string& k) { return s[k] ? s[k].Scalar() : std::string(); };
  // CSV fields with a comma (the run folders, failure reasons) are quoted.
  auto field = [](const std::string& v) {
    return v.find(',') == std::string::npos && v.find('"') == std::string::npos ? v : "\"" + v + "\"";
  };
  csv << "run";
  for (const std::string& a : sweep.axes) csv << "," << a;
  for (const std::string& k : keys) csv << "," << k;
  csv << "\n";
  md << "| run |";
  for (const std::string& a : sweep.axes) md << " " << a << " |";
  for (const std::string& c : sweep.columns) md << " " << c << " |";
  md << "\n|---|";
  for (size_t i = 0; i < sweep.axes.size() + sweep.columns.size(); ++i) md << "---|";
  md << "\n";
  for (const auto& [run, s] : rows) {
    csv << field(run->folder);
    md << "| " << run->folder << " |";
    for (const auto& label : run->labels) {
      csv << "," << field(label.second);
      md << " " << label.second << " |";
    }
    for (const std::string& k : keys) csv << "," << field(value(s, k));
    for (const std::string& c : sweep.columns) md << " " << value(s, c) << " |";
    csv << "\n";
    md << "\n";
  }
  csv_file.commit();
  md_file.commit();
}

}  // namespace quietstep::experiments
