#pragma once
// The limits of the safety layer: the safety monitor (safety_monitor.h), the command guard and
// its start gate (command_guard.h).
#include "quietstep/common/settings.h"

namespace quietstep::safety {

struct SafetySettings {
  double max_roll = 0.7;          // rad
  double max_pitch = 0.7;         // rad
  double min_height = 0.12;       // m, trunk origin above the ground
  int max_wbc_failures = 5;       // consecutive ticks holding the last command before damping
  int max_rejected_samples = 10;  // consecutive rejected sensor samples (20 ms) before damping
  double damping_kd = 2.0;        // joint damping of the safe mode
  // The command guard (safety/command_guard.h).
  double power_limit = 800.0;  // W, sum of |tau_est qd| over the joints (Unitree's PowerProtect range: 100..1000)
  double comm_timeout = 0.02;  // s without a valid robot state (hardware loop) before damping
  double max_foot_height_spread = 0.25;  // m between the highest and the lowest planned-stance foot
  // Start-up check: the stand-up waits for this many consecutive sane samples while passive.
  int start_samples = 50;              // 0.1 s at 500 Hz
  double start_max_tilt = 0.35;        // rad from level: upright or lying on its belly, not on its side
  double start_joint_margin = 0.1;     // rad allowed beyond the SDK joint limits (the Go1 SDK's table)
  double start_max_gyro = 0.5;         // rad/s: the trunk must be still
  double start_accel_tolerance = 2.0;  // m/s^2 between |IMU specific force| and g: still, and a live IMU
};
void describe(SettingsVisitor& v, SafetySettings& s);

}  // namespace quietstep::safety
