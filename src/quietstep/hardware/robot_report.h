#pragma once
// What `quietstep robot` says at the end of a run: the report on the terminal and summary.json
// (trips with cause and time, packet statistics, loop timing, the MPC's solve times).
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "quietstep/common/realtime_loop.h"
#include "quietstep/robot/go1/go1_robot.h"

namespace quietstep::hardware {

struct Trip {
  std::string cause, detail;
  double time = 0.0, monotonic = 0.0;  // s, controller time and CLOCK_MONOTONIC
};

// Everything the report and the summary tell about one run.
struct RobotRunRecord {
  std::string robot;  // ip:port
  std::string controller, crc, end_reason;
  bool dry_run = false;
  double start_monotonic_s = 0.0, first_state_monotonic_s = 0.0, wall_time_s = 0.0;
  double comm_timeout_s = 0.0, period_s = 0.0;
  std::array<double, 5> mode_entered_monotonic_s{};  // per behavior::Mode; -1 when never entered
  std::optional<Trip> trip;
  robot::go1::Go1RobotStats link;
  LoopTimingStats loop;
  std::vector<double> mpc_solve_times_s;
  int mpc_failures = 0;
  long sensor_rejections = 0;
  std::string output_dir;  // "" when nothing was written
};

std::string reportText(const RobotRunRecord& record);
std::string summaryJson(const RobotRunRecord& record);

}  // namespace quietstep::hardware
