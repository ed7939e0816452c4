#pragma once
// `quietstep robot`: the controller driving a Go1 (or `quietstep emulate-go1`) over the
// low-level UDP interface (docs/hardware.md). One 500 Hz real-time loop:
//
//   read the newest LowState -> report its age to the watchdog -> operator commands and the
//   script (--start, --walk-after, --duration) -> controller.tick -> write the LowCmd
//   (damping only with --dry-run)
//
// with the MPC on its own thread (the runner's real-time mode) and the keyboard and command
// socket on a third (operator_input.h). Ctrl-C, `quit` or --duration: damping for 1 s, then
// exit. Writes log.csv (one row per tick, tick_log.h) and summary.json (robot_report.h) to --out.
#include <atomic>
#include <cstdint>
#include <string>

#include "quietstep/control/controller_factory.h"
#include "quietstep/robot/go1/go1_mapping.h"
#include "quietstep/robot/go1/go1_protocol.h"

namespace quietstep::hardware {

struct RobotOptions {
  std::string robot_ip = "192.168.123.10";  // the leg MCU (the Go1's low-level network)
  int robot_port = 8007;
  int local_port = 8090;
  // The controller (its MPC always real-time here; the thread's priority and CPU from --mpc-*).
  control::ControllerSpec controller;
  std::string crc = "plain";  // of the commands sent; states are accepted in either form
  bool dry_run = false;
  int rt_priority = 0, cpu = -1;  // the 500 Hz loop
  int command_port = 8091;        // 0 = no command socket
  double speed = 0.0;             // m/s, initial forward target
  bool start = false;             // request the stand-up at once
  double walk_after = -1.0;       // s after the start request: go (< 0: never)
  double duration = 0.0;          // s after the first state (0: until Ctrl-C / quit)
  double wait_for_state = 5.0;    // s for the first valid state
  double foot_force_scale = robot::go1::kDefaultFootForceScale;
  std::string output_dir = "out/robot";  // "" = nothing written
};

// Runs until the end; returns 0, or 2 when the controller tripped to damping (the trip is
// printed and in summary.json). Throws std::exception with one clear line on bad options, a
// port in use or no state from the robot. `interrupted` (set by a signal handler) quits.
int runRobot(const RobotOptions& options, const std::atomic<bool>& interrupted);

// Shared with emulate-go1.
robot::go1::CrcForm parseCrc(const std::string& text, const char* command);   // plain | obfuscated
std::uint16_t portOption(int port, const char* option, const char* command);  // [0, 65535]

}  // namespace quietstep::hardware
