// The quietstep command as a user runs it: exit codes, the one-line errors, the
// files it writes.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "support/cli.h"

namespace {

using Result = quietstep::test::CliResult;
using quietstep::test::runCli;

int lineCount(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(Cli, HelpDocumentsTheRunOptions) {
  const Result r = runCli("run --help");
  EXPECT_EQ(r.status, 0);
  for (const char* option : {"--controller", "--speed", "--duration", "--scene", "--out", "--config", "--yaw-rate"})
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
}

TEST(Cli, BadInputGivesOneErrorLineAndNonZeroExit) {
  for (const char* args : {"run --controller nope --out ''", "run --scene nope --out ''",
                           "run --config /no/such.yaml --out ''", "run --duration -3 --out ''"}) {
    const Result r = runCli(args);
    EXPECT_EQ(r.status, 1) << args;
    EXPECT_EQ(lineCount(r.out), 1) << args << ": " << r.out;
    EXPECT_NE(r.out.find("error"), std::string::npos) << r.out;
  }
  for (const char* args : {"run --speed fast", "run --bogus", "", "run --config ''"}) {
    const Result r = runCli(args);
    EXPECT_EQ(r.status, 1) << args;
    EXPECT_EQ(lineCount(r.out), 1) << args << ": " << r.out;
  }
  EXPECT_NE(runCli("run --speed fast").out.find("--speed"), std::string::npos);
  EXPECT_NE(runCli("run --config ''").out.find("--config"), std::string::npos);
  // A directory or an empty file as the profile: one line naming it.
  const std::string dir = std::filesystem::temp_directory_path().string();
  const Result r = runCli("run --config " + dir + " --out ''");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find(dir + "' is a directory"), std::string::npos) << r.out;
}

TEST(Cli, ScenarioAndSweepErrorsAreOneLine) {
  struct Case {
    const char* args;
    const char* names;
  };
  for (const Case& c : {Case{"run --scenario /no/such.yaml --out ''", "/no/such.yaml"},
                        Case{"run --scenario config/scenarios/e1-balance.yaml --speed 1 --out ''", "--speed"},
                        Case{"sweep /no/such-sweep.yaml", "/no/such-sweep.yaml"}, Case{"sweep", "file"},
                        Case{"sweep config/experiments/e1-balance.yaml --jobs 0", "--jobs"}}) {
    const Result r = runCli(c.args);
    EXPECT_EQ(r.status, 1) << c.args;
    EXPECT_EQ(lineCount(r.out), 1) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find(c.names), std::string::npos) << c.args << ": " << r.out;
  }
}

TEST(Cli, RunWritesTheLogAndSummary) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "quietstep_cli_test";
  std::filesystem::remove_all(dir);
  const std::string audio = (dir / "run.wav").string();
  std::filesystem::create_directories(dir);
  const Result r = runCli("run --duration 1 --speed 0.5 --out " + dir.string() + " --audio " + audio);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("did not fall"), std::string::npos) << r.out;
  // The sonification: the whole run (3.5 s of simulation at 16 kHz), said to be one.
  EXPECT_NE(r.out.find(audio + " (a sonification of the simulation, not a recording)"), std::string::npos) << r.out;
  EXPECT_NEAR(static_cast<double>(std::filesystem::file_size(audio)), 44.0 + 2.0 * 56000.0, 4.0);
  std::ifstream summary(dir / "summary.json");
  std::stringstream json;
  json << summary.rdbuf();
  for (const char* key : {"\"fell\": false", "\"duration_s\"", "\"mean_forward_speed_mps\"", "\"rms_roll_rate_radps\"",
                          "\"rms_pitch_rate_radps\"", "\"max_abs_roll_rad\"", "\"max_abs_pitch_rad\""})
    EXPECT_NE(json.str().find(key), std::string::npos) << key;
  std::ifstream log(dir / "log.csv");
  std::string header;
  std::getline(log, header);
  for (const char* column : {"t,mode,x,y,z", "q_FR_hip", "qd_RL_calf", "tau_FL_thigh", "contact_FR", "force_RL",
                             "cmd_vx"})
    EXPECT_NE(header.find(column), std::string::npos) << column;
  long rows = 0;
  for (std::string line; std::getline(log, line);) ++rows;
  EXPECT_GT(rows, 1000);  // 3.5 s at 500 Hz
}

// A full disk: the shell's file-size limit stands in for it (writes past it fail with EFBIG; SIGXFSZ
// ignored, which the command inherits). The run is an error naming the file it could not write, with
// a non-zero exit, and leaves no half-written output (nor a .tmp) behind.
TEST(Cli, AFullDiskIsAnErrorAndLeavesNoHalfWrittenFile) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "quietstep_full_disk_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const Result r = quietstep::test::runShell("sh -c \"trap '' XFSZ; ulimit -f 400; exec " + std::string(QUIETSTEP_CLI) +
                                             " run --duration 1 --speed 0.5 --out " + dir.string() + "\"");
  EXPECT_NE(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("log.csv"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("failed"), std::string::npos) << r.out;
  EXPECT_EQ(lineCount(r.out), 1) << r.out;
  for (const char* name : {"log.csv", "log.csv.tmp", "summary.json", "summary.json.tmp"})
    EXPECT_FALSE(std::filesystem::exists(dir / name)) << name;
}

// quietstep listen: both profiles' walks sonified, and the A/B file that holds one, a second's
// silence and the other.
TEST(Cli, ListenWritesBothProfilesAndTheirComparison) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "quietstep_cli_listen";
  std::filesystem::remove_all(dir);
  const Result r = runCli("listen --speed 0.6 --duration 1 --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("a sonification of the simulation, not a recording"), std::string::npos) << r.out;
  const auto samples = [&](const char* name) {
    return (static_cast<double>(std::filesystem::file_size(dir / name)) - 44.0) / 2.0;
  };
  EXPECT_NEAR(samples("quiet.wav"), 16000.0, 2.0);  // the 1 s walk at 16 kHz
  EXPECT_NEAR(samples("default-like.wav"), 16000.0, 2.0);
  EXPECT_DOUBLE_EQ(samples("quiet-then-default-like.wav"),
                   samples("quiet.wav") + 16000.0 + samples("default-like.wav"));
  EXPECT_EQ(runCli("listen --speed -1").status, 1);
}

TEST(Cli, EchoConfigPrintsTheEffectiveProfile) {
  const Result r = runCli("run --echo-config");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("\n  horizon: 24 "), std::string::npos) << r.out;  // the quiet profile (nmpc)
  const Result cmpc = runCli("run --controller cmpc --echo-config");
  EXPECT_NE(cmpc.out.find("\n  horizon: 20 "), std::string::npos) << cmpc.out;  // the embedded defaults
}

}  // namespace
