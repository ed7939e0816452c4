// The Go1 UDP back-end against the robot emulator.
//
// FaultyLink: the emulator's seeded fault injection (rates, corruption, delays, reordering).
// Emulator in process: a Go1Robot receives the lying robot's states over loopback.
// End to end (the "done when"): `quietstep emulate-go1` and `quietstep robot` as two
// processes over loopback UDP with 5 % loss and 2 ms jitter: the robot stands up and walks at
// 1.0 m/s for 10 s without falling (the emulator's ground truth); then the emulator stops
// sending and the controller enters damping within its watchdog time (the two summaries'
// CLOCK_MONOTONIC stamps). Both processes are always killed at the end (RAII, and
// PR_SET_PDEATHSIG if this test process dies); every wait has a hard timeout. The loops run
// under SCHED_FIFO when permitted; a run whose link stalled before the planned stop (an
// overloaded machine) is repeated once, with the first run's output printed.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "quietstep/common/legs.h"
#include "quietstep/robot/go1/go1_robot.h"
#include "quietstep/sim/go1_emulator.h"

namespace quietstep::sim {
namespace {

namespace fs = std::filesystem;
namespace rg = robot::go1;

// ---------------------------------------------------------------- FaultyLink

std::vector<std::uint8_t> datagram(int k) {
  std::vector<std::uint8_t> d(64);
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = static_cast<std::uint8_t>(k * 7 + static_cast<int>(i));
  return d;
}

TEST(FaultyLink, DropRateIsTheConfiguredProbabilityAndTheSeedRepeatsIt) {
  LinkFaults f;
  f.drop = 0.05;
  FaultyLink a(f, 11, 0.002), b(f, 11, 0.002), c(f, 12, 0.002);
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const auto d = datagram(k);
    for (FaultyLink* link : {&a, &b, &c}) link->offer(d.data(), d.size(), 0.002 * k);
  }
  // Binomial(20000, 0.05): mean 1000, sigma 30.8; 5 sigma either side.
  EXPECT_NEAR(static_cast<double>(a.counts().dropped), 1000.0, 155.0);
  EXPECT_EQ(a.counts().dropped, b.counts().dropped);
  EXPECT_NE(a.counts().dropped, c.counts().dropped);  // another seed, another sequence
  const auto released = a.release(1e9);
  EXPECT_EQ(released.size(), n - a.counts().dropped);
  EXPECT_EQ(a.counts().delivered, released.size());
  EXPECT_EQ(a.counts().corrupted, 0u);
  for (std::size_t i = 1; i < released.size(); ++i)
    EXPECT_LE(released[i - 1].due, released[i].due);  // no delay: offer order
}

TEST(FaultyLink, ACorruptedDatagramDiffersInExactlyOneByte) {
  LinkFaults f;
  f.corrupt = 0.5;
  FaultyLink link(f, 3, 0.002);
  const int n = 400;
  for (int k = 0; k < n; ++k) {
    const auto d = datagram(k);
    link.offer(d.data(), d.size(), 0.002 * k);
  }
  const auto out = link.release(1e9);
  ASSERT_EQ(out.size(), static_cast<std::size_t>(n));
  std::uint64_t corrupted = 0;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const auto original = datagram(static_cast<int>(k));
    int differing = 0;
    for (std::size_t i = 0; i < original.size(); ++i) differing += out[k].bytes[i] != original[i];
    EXPECT_EQ(differing, out[k].corrupted ? 1 : 0) << k;
    corrupted += out[k].corrupted;
  }
  EXPECT_EQ(corrupted, link.counts().corrupted);
  EXPECT_NEAR(static_cast<double>(corrupted), 200.0, 50.0);  // Binomial(400, 0.5): sigma 10
}

TEST(FaultyLink, DelayAndJitterHoldEachDatagramWithinItsWindow) {
  LinkFaults f;
  f.delay = 0.010;
  f.jitter = 0.002;
  FaultyLink link(f, 5, 0.002);
  for (int k = 0; k < 100; ++k) {
    const auto d = datagram(k);
    link.offer(d.data(), d.size(), 1.0 + 0.002 * k);
  }
  EXPECT_TRUE(link.release(1.0 + 0.0099).empty());  // nothing before the fixed delay
  ASSERT_TRUE(link.nextDue().has_value());
  EXPECT_GE(*link.nextDue(), 1.010);
  EXPECT_LE(*link.nextDue(), 1.012);
  const auto out = link.release(10.0);
  ASSERT_EQ(out.size(), 100u);
  double min_extra = 1.0, max_extra = 0.0;
  // Datagram k (unique bytes for k < 256) was offered at 1 + 0.002 k.
  for (int k = 0; k < 100; ++k) {
    bool found = false;
    for (const auto& d : out) {
      if (d.bytes != datagram(k)) continue;
      found = true;
      const double extra = d.due - (1.0 + 0.002 * k);
      min_extra = std::min(min_extra, extra);
      max_extra = std::max(max_extra, extra);
    }
    EXPECT_TRUE(found) << k;
  }
  EXPECT_GE(min_extra, 0.010 - 1e-12);
  EXPECT_LE(max_extra, 0.012 + 1e-12);
  EXPECT_GT(max_extra - min_extra, 0.001);  // the jitter is really drawn
}

TEST(FaultyLink, AReorderedDatagramIsOvertakenByTheNextOne) {
  LinkFaults f;
  f.reorder = 0.3;
  FaultyLink link(f, 9, 0.002);
  const int n = 1000;
  for (int k = 0; k < n; ++k) {
    std::vector<std::uint8_t> d = {static_cast<std::uint8_t>(k & 0xFF), static_cast<std::uint8_t>(k >> 8)};
    link.offer(d.data(), d.size(), 0.002 * k);
  }
  const auto out = link.release(1e9);
  ASSERT_EQ(out.size(), static_cast<std::size_t>(n));
  int inversions = 0;  // adjacent pairs out of offer order
  for (std::size_t i = 1; i < out.size(); ++i) {
    const int prev = out[i - 1].bytes[0] | (out[i - 1].bytes[1] << 8);
    const int next = out[i].bytes[0] | (out[i].bytes[1] << 8);
    inversions += next < prev;
  }
  EXPECT_GT(link.counts().reordered, 200u);
  // A held datagram is overtaken by its successor unless that one is held too.
  EXPECT_GT(inversions, 100);
  EXPECT_LE(inversions, static_cast<int>(link.counts().reordered));
}

TEST(FaultyLink, BadFaultsNameTheField) {
  const auto message = [](LinkFaults f) {
    try {
      f.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  LinkFaults f;
  f.drop = 1.5;
  EXPECT_NE(message(f).find("drop"), std::string::npos);
  f = {};
  f.corrupt = -0.1;
  EXPECT_NE(message(f).find("corrupt"), std::string::npos);
  f = {};
  f.jitter = std::nan("");
  EXPECT_NE(message(f).find("jitter"), std::string::npos);
  f = {};
  f.delay = 2.0;
  EXPECT_NE(message(f).find("delay"), std::string::npos);
  f = {};
  f.reorder = 2.0;
  EXPECT_NE(message(f).find("reorder"), std::string::npos);
  EXPECT_EQ(message(LinkFaults{}), "");
}

// ---------------------------------------------------------------- processes and ports

// A free UDP port on 127.0.0.1 (bound, read, released: another process could take it in
// between, which the caller would see as a bind error).
std::uint16_t freeUdpPort() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  socklen_t length = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &length);
  ::close(fd);
  return ntohs(addr.sin_port);
}

// A child process running the quietstep CLI, its stdout and stderr in a file, stdin /dev/null.
// It dies with this process (PR_SET_PDEATHSIG) and is killed by the destructor if still running.
class CliProcess {
 public:
  CliProcess(const std::vector<std::string>& args, const fs::path& output) : output_(output) {
    std::vector<std::string> all = {QUIETSTEP_CLI};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string out = output.string();
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ == 0) {  // only async-signal-safe calls until exec
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);
      const int in = ::open("/dev/null", O_RDONLY);
      const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (in < 0 || fd < 0) ::_exit(127);
      ::dup2(in, STDIN_FILENO);
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  ~CliProcess() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  CliProcess(const CliProcess&) = delete;
  CliProcess& operator=(const CliProcess&) = delete;

  // The exit code, or nullopt if it did not exit within `timeout` s (or was killed by a signal).
  std::optional<int> wait(double timeout) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    while (running()) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        if (WIFEXITED(status)) exit_code_ = WEXITSTATUS(status);
        break;
      }
      if (std::chrono::steady_clock::now() > deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return exit_code_;
  }
  void signal(int sig) {
    if (running()) ::kill(pid_, sig);
  }
  bool running() const { return pid_ > 0; }
  std::string output() const {
    std::ifstream in(output_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
  fs::path output_;
};

// Sends one line to the robot's command socket and returns the reply ("" on no reply).
std::string ask(std::uint16_t port, const std::string& line) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  timeval timeout{0, 300000};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(port);
  ::sendto(fd, line.data(), line.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
  char buffer[512];
  const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
  ::close(fd);
  return n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : "";
}

fs::path scratchDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("quietstep-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// ---------------------------------------------------------------- the emulator in process

TEST(Go1Emulator, SendsTheLyingRobotsStatesAndTakesCommands) {
  Go1EmulatorConfig config;
  config.port = freeUdpPort();
  rg::Go1RobotConfig robot_config;
  robot_config.udp.local = {"127.0.0.1", 0};
  robot_config.udp.remote = {"127.0.0.1", config.port};
  rg::Go1Robot controller(robot_config);
  config.controller_port = controller.localPort();
  config.duration = 0.3;
  Go1Emulator emulator(config);
  Go1EmulatorSummary summary;
  std::thread runner([&] { summary = emulator.run(); });
  const LowCommand passive = LowCommand::damping(0.5);
  std::uint32_t previous_tick = 0;
  int tick_steps = 0, tick_other = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(250);
  while (std::chrono::steady_clock::now() < end) {
    controller.read();
    if (controller.hasState()) {
      const std::uint32_t tick = controller.lastPacket()->tick;
      if (previous_tick != 0 && tick != previous_tick) (tick - previous_tick) % 2 == 0 ? ++tick_steps : ++tick_other;
      previous_tick = tick;
    }
    controller.write(passive);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  runner.join();
  ASSERT_TRUE(controller.hasState());
  const rg::Go1RobotStats stats = controller.stats();
  EXPECT_GT(stats.packets.accepted, 50u);  // 500 Hz for ~0.25 s
  EXPECT_EQ(stats.packets.refusedTotal(), 0u);
  EXPECT_GT(tick_steps, 20);
  EXPECT_EQ(tick_other, 0);  // the tick advances in whole 2 ms cycles
  // The lying keyframe: thighs near 1.25 rad, calves near -2.7 rad, foot sensors on the wire.
  const SensorData s = controller.read();
  for (Leg leg : kAllLegs) {
    EXPECT_NEAR(s.q[jointIndex(leg, JointRole::Thigh)], 1.25, 0.2) << legName(leg);
    EXPECT_NEAR(s.q[jointIndex(leg, JointRole::Calf)], -2.7, 0.2) << legName(leg);
  }
  EXPECT_GT(s.imu_accel_body.z(), 8.0);  // lying still: the IMU reads +g up
  EXPECT_NEAR(s.imu_orientation.norm(), 1.0, 1e-3);
  EXPECT_GT(summary.commands.accepted, 20u);
  EXPECT_EQ(summary.commands.refusedTotal(), 0u);
  EXPECT_GT(summary.first_command_monotonic_s, summary.start_monotonic_s - 1.0);
  EXPECT_FALSE(summary.fell);
  EXPECT_LT(summary.stood_up_s, 0.0);  // passive: it never stood up
  EXPECT_EQ(summary.first_damping_command_monotonic_s, -1.0);  // damping while lying does not count
  EXPECT_NEAR(summary.emulated_s, 0.3, 0.0021);
}

TEST(Go1Emulator, BadOptionsNameTheOption) {
  const auto message = [](Go1EmulatorConfig c) {
    c.port = 0;
    try {
      Go1Emulator e(c);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Go1EmulatorConfig c;
  c.faults.drop = 2.0;
  EXPECT_NE(message(c).find("drop"), std::string::npos);
  c = {};
  c.duration = -1.0;
  EXPECT_NE(message(c).find("--duration"), std::string::npos);
  c = {};
  c.scene = "no-such-scene";
  EXPECT_NE(message(c).find("no-such-scene"), std::string::npos);
  c = {};
  c.address = "localhost";
  EXPECT_NE(message(c).find("localhost"), std::string::npos);
  c = {};
  c.command_delay = 1.0;
  EXPECT_NE(message(c).find("--command-delay"), std::string::npos);
}

// ---------------------------------------------------------------- the CLI's errors

int lineCount(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(Go1Cli, BadOptionsAndNoRobotGiveOneErrorLine) {
  const fs::path dir = scratchDir("go1-cli");
  const std::string free_port = std::to_string(freeUdpPort());
  struct Case {
    std::vector<std::string> args;
    std::string names;     // what the error line must name
    bool one_line = true;  // false: the run started (its banner line) before it failed
  };
  const std::vector<Case> cases = {
      {{"robot", "--crc", "bogus", "--command-port", "0", "--out", ""}, "--crc"},
      {{"robot", "--walk-after", "1", "--command-port", "0", "--out", ""}, "--walk-after needs --start"},
      {{"robot", "--speed", "9", "--command-port", "0", "--out", ""}, "--speed"},
      {{"robot", "--robot-ip", "robot.local", "--command-port", "0", "--out", ""}, "robot.local"},
      {{"robot", "--robot-port", "70000", "--command-port", "0", "--out", ""}, "--robot-port"},
      {{"robot", "--robot-ip", "127.0.0.1", "--robot-port", free_port, "--local-port", "0", "--command-port", "0",
        "--wait", "0.3", "--out", ""},
       "no valid LowState from 127.0.0.1:" + free_port, false},
      {{"emulate-go1", "--drop", "2", "--out", ""}, "drop"},
      {{"emulate-go1", "--crc", "rot13", "--out", ""}, "--crc"},
      {{"emulate-go1", "--scene", "no-such-scene", "--out", ""}, "no-such-scene"},
  };
  int k = 0;
  for (const Case& c : cases) {
    CliProcess p(c.args, dir / ("case" + std::to_string(k++) + ".txt"));
    const std::optional<int> code = p.wait(30.0);
    ASSERT_TRUE(code.has_value()) << c.names;
    const std::string out = p.output();
    EXPECT_EQ(*code, 1) << c.names << ": " << out;
    EXPECT_EQ(lineCount(out), c.one_line ? 1 : 2) << c.names << ": " << out;
    EXPECT_NE(out.find("error"), std::string::npos) << out;
    EXPECT_NE(out.find(c.names), std::string::npos) << c.names << ": " << out;
  }
  fs::remove_all(dir);
}

// ---------------------------------------------------------------- end to end

TEST(Go1EndToEnd, DryRunComputesButSendsOnlyDamping) {
  const fs::path dir = scratchDir("go1-dry");
  const std::uint16_t robot_port = freeUdpPort(), controller_port = freeUdpPort();
  CliProcess emulator({"emulate-go1", "--port", std::to_string(robot_port), "--controller-port",
                       std::to_string(controller_port), "--duration", "30", "--out", (dir / "emulator").string()},
                      dir / "emulator.txt");
  CliProcess robot({"robot", "--robot-ip", "127.0.0.1", "--robot-port", std::to_string(robot_port), "--local-port",
                    std::to_string(controller_port), "--command-port", "0", "--dry-run", "--start", "--duration", "2",
                    "--out", (dir / "robot").string()},
                   dir / "robot.txt");
  const std::optional<int> robot_exit = robot.wait(30.0);
  emulator.signal(SIGTERM);
  const std::optional<int> emulator_exit = emulator.wait(10.0);
  ASSERT_TRUE(robot_exit.has_value()) << robot.output();
  ASSERT_TRUE(emulator_exit.has_value()) << emulator.output();
  const YAML::Node emu = YAML::LoadFile((dir / "emulator" / "summary.json").string());
  const YAML::Node ctl = YAML::LoadFile((dir / "robot" / "summary.json").string());
  EXPECT_TRUE(ctl["dry_run"].as<bool>());
  EXPECT_GE(ctl["modes"]["stand_up_monotonic_s"].as<double>(), 0.0) << robot.output();  // the controller stood up...
  EXPECT_GT(emu["commands"]["accepted"].as<double>(), 500.0);
  EXPECT_EQ(emu["non_damping_commands"].as<int>(), 0);  // ...but the robot only ever got damping
  EXPECT_LT(emu["stood_up_s"].as<double>(), 0.0);
  if (!HasFailure()) fs::remove_all(dir);
}

// SCHED_FIFO is used when permitted (root, CAP_SYS_NICE, an rtprio limit): the two 500 Hz loops
// then keep their deadlines however loaded the machine is. Their ticks are well under 1 ms.
bool realtimePermitted() {
  bool permitted = false;
  std::thread probe([&permitted] {
    sched_param param{};
    param.sched_priority = 1;
    permitted = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
  });
  probe.join();
  return permitted;
}

std::vector<std::string> realtimeOptions(bool robot) {
  if (!realtimePermitted()) return {};
  std::vector<std::string> options = {"--rt-priority", "30"};
  if (robot) options.insert(options.end(), {"--mpc-priority", "20"});
  return options;
}

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

constexpr double kStopAfter = 16.0;  // s after the first command: stand-up, 2.5 s to go, ramp, > 10 s walking
constexpr double kRobotDuration = 16.5;

// One run of the two processes: their exit codes, outputs and summaries, and the command
// socket's replies.
struct WalkRun {
  std::optional<int> robot_exit, emulator_exit;
  std::string robot_output, emulator_output;
  std::string status_reply, bad_reply, speed_reply;
  YAML::Node emu, ctl;  // null when a summary is missing
  double wall_s = 0.0;

  // The controller tripped on comm_lost while the emulator was still sending: the link stalled
  // (an overloaded machine without real-time priority), not what the test is about.
  bool linkStalled() const {
    if (!emu || !ctl || ctl["trips"].size() != 1 || ctl["trips"][0]["cause"].as<std::string>() != "comm_lost")
      return false;
    const double stop = emu["stop_sending_monotonic_s"].as<double>();
    return stop < 0.0 || ctl["trips"][0]["monotonic_s"].as<double>() < stop;
  }
};

YAML::Node loadIfPresent(const fs::path& path) { return fs::exists(path) ? YAML::LoadFile(path.string()) : YAML::Node(); }

WalkRun runWalk(const fs::path& dir) {
  fs::create_directories(dir);
  const std::uint16_t robot_port = freeUdpPort(), controller_port = freeUdpPort(), command_port = freeUdpPort();
  const auto wall_start = std::chrono::steady_clock::now();
  CliProcess emulator(concat({"emulate-go1", "--port", std::to_string(robot_port), "--controller-port",
                              std::to_string(controller_port), "--duration", "60", "--drop", "0.05", "--jitter",
                              "0.002", "--stop-after", std::to_string(kStopAfter), "--seed", "7", "--out",
                              (dir / "emulator").string()},
                             realtimeOptions(false)),
                      dir / "emulator.txt");
  CliProcess robot(concat({"robot", "--robot-ip", "127.0.0.1", "--robot-port", std::to_string(robot_port),
                           "--local-port", std::to_string(controller_port), "--command-port",
                           std::to_string(command_port), "--start", "--walk-after", "2.5", "--speed", "1.0",
                           "--duration", std::to_string(kRobotDuration), "--out", (dir / "robot").string()},
                          realtimeOptions(true)),
                   dir / "robot.txt");
  WalkRun run;
  // The operator socket answers while the robot runs.
  for (int attempt = 0; attempt < 30 && run.status_reply.rfind("ok mode", 0) != 0; ++attempt) {
    run.status_reply = ask(command_port, "status");
    if (run.status_reply.rfind("ok mode", 0) != 0) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  run.bad_reply = ask(command_port, "jump");
  run.speed_reply = ask(command_port, "speed 1.0");

  run.robot_exit = robot.wait(kRobotDuration + 20.0);
  emulator.signal(SIGTERM);
  run.emulator_exit = emulator.wait(10.0);
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  run.robot_output = robot.output();
  run.emulator_output = emulator.output();
  run.emu = loadIfPresent(dir / "emulator" / "summary.json");
  run.ctl = loadIfPresent(dir / "robot" / "summary.json");
  return run;
}

TEST(Go1EndToEnd, WalksTenSecondsOverALossyLinkThenTheWatchdogDamps) {
  const fs::path dir = scratchDir("go1-e2e");
  std::printf("real-time priority: %s\n", realtimePermitted() ? "SCHED_FIFO" : "not permitted, normal scheduling");
  WalkRun run = runWalk(dir / "run1");
  if (run.linkStalled()) {  // one retry, said out loud; a second stall fails below
    std::printf("the link stalled (the emulator's worst wake-up delay %.1f ms): running again\n%s",
                1e3 * run.emu["loop"]["lateness_max_s"].as<double>(), run.robot_output.c_str());
    run = runWalk(dir / "run2");
  }
  std::printf("end-to-end wall time %.1f s\n--- robot\n%s--- emulator\n%s", run.wall_s, run.robot_output.c_str(),
              run.emulator_output.c_str());
  ASSERT_TRUE(run.robot_exit.has_value()) << "robot did not exit in time\n" << run.robot_output;
  ASSERT_TRUE(run.emulator_exit.has_value()) << "emulator did not exit in time\n" << run.emulator_output;
  EXPECT_EQ(*run.robot_exit, 2) << run.robot_output;  // 2: it tripped (the watchdog, as intended)
  EXPECT_EQ(*run.emulator_exit, 0) << run.emulator_output;
  EXPECT_EQ(run.status_reply.rfind("ok mode", 0), 0u) << run.status_reply;
  EXPECT_EQ(run.bad_reply.rfind("error: unknown command 'jump'", 0), 0u) << run.bad_reply;
  EXPECT_EQ(run.speed_reply, "ok");
  ASSERT_TRUE(run.emu && run.ctl) << "a summary is missing";
  const YAML::Node& emu = run.emu;
  const YAML::Node& ctl = run.ctl;

  // Stood up and walked 10 s at 1.0 m/s without falling (ground truth).
  EXPECT_FALSE(emu["fell"].as<bool>()) << emu["fall_reason"].as<std::string>();
  EXPECT_GE(emu["stood_up_s"].as<double>(), 0.0);
  EXPECT_GE(emu["steady_time_s"].as<double>(), 10.0);
  EXPECT_NEAR(emu["steady_forward_speed_mps"].as<double>(), 1.0, 0.1);
  EXPECT_GE(emu["distance_m"].as<double>(), 10.0);

  // 5 % of the states were lost on the way, and the controller counted them as gaps.
  const double offered = emu["state_link"]["offered"].as<double>();
  const double dropped = emu["state_link"]["dropped"].as<double>();
  const double sigma = std::sqrt(offered * 0.05 * 0.95);
  EXPECT_NEAR(dropped, 0.05 * offered, 5.0 * sigma);
  const double accepted = ctl["packets"]["accepted"].as<double>();
  const double lost = ctl["packets"]["lost"].as<double>();
  EXPECT_NEAR(lost / (lost + accepted), 0.05, 5.0 * std::sqrt(0.05 * 0.95 / (lost + accepted)));
  EXPECT_EQ(ctl["packets"]["refused_total"].as<int>(), 0);
  EXPECT_GT(emu["command_link"]["dropped"].as<double>(), 0.0);  // commands were lost too
  EXPECT_GT(emu["non_damping_commands"].as<double>(), 5000.0);   // stand-up and walking commands

  // The watchdog: damping comm_timeout after the last state left the emulator, give or take
  // the loop's timing (the receive time is stamped at the next tick's read, the trip at the
  // tick after the timeout: two periods plus two worst-case wake-up delays).
  ASSERT_EQ(ctl["trips"].size(), 1u) << run.robot_output;
  EXPECT_EQ(ctl["trips"][0]["cause"].as<std::string>(), "comm_lost");
  const double timeout = ctl["comm_timeout_s"].as<double>();
  const double period = ctl["loop"]["period_s"].as<double>();
  const double lateness = ctl["loop"]["lateness_max_s"].as<double>();
  const double last_state = emu["last_state_sent_monotonic_s"].as<double>();
  const double trip = ctl["trips"][0]["monotonic_s"].as<double>();
  EXPECT_GE(trip, emu["stop_sending_monotonic_s"].as<double>())
      << "tripped while states were flowing; the emulator's worst wake-up delay was "
      << 1e3 * emu["loop"]["lateness_max_s"].as<double>() << " ms (watchdog " << 1e3 * timeout
      << " ms): without real-time priority this machine may be too loaded for the test";
  EXPECT_GE(trip - last_state, timeout - 1e-4);
  EXPECT_LE(trip - last_state, timeout + 2.0 * period + 2.0 * lateness + 1e-3);
  EXPECT_GE(emu["stop_sending_monotonic_s"].as<double>(), ctl["modes"]["walk_monotonic_s"].as<double>() + 10.0);
  // The emulator saw the damping commands after the trip.
  EXPECT_GE(emu["first_damping_command_monotonic_s"].as<double>(), trip);
  std::printf("time to damping after the last state: %.1f ms (watchdog %.0f ms)\n", 1e3 * (trip - last_state),
              1e3 * timeout);
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace quietstep::sim
