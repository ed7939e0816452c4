#pragma once
// The operator's keyboard and local command socket for `quietstep robot` (docs/hardware.md),
// served on their own thread. Both give the text commands of behavior/operator_command.h; the
// control loop drains them every tick and publishes a status snapshot that `status` reports.
//
// Command socket: UDP on 127.0.0.1:port. A datagram holds one or more lines; each line is one
// command and gets one reply datagram: "ok", "ok <status>" for status, or "error: <why>".
// Keys (only when stdin is a terminal; raw mode, restored on exit): s start, g go, space stop,
// e e-stop, up/down speed +-0.1 m/s, left/right yaw rate +-0.1 rad/s, 0 zero speed, i status,
// q quit. Ctrl-C still signals.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "quietstep/behavior/behavior_fsm.h"
#include "quietstep/behavior/operator_command.h"

namespace quietstep::hardware {

// What `status` reports.
struct OperatorStatus {
  behavior::Mode mode = behavior::Mode::kPassive;
  double time = 0.0;  // s, controller time
  planning::VelocityCommand target;
  double state_age = 0.0;     // s
  std::uint64_t lost = 0;     // states lost so far
  std::string trip = "none";  // the trip's cause
};
// "mode walk time 12.345 target 1.00 0.00 0.00 state_age_ms 1.2 lost 10 trip none"
std::string statusText(const OperatorStatus& status);

class OperatorInput {
 public:
  // port 0: no socket. Throws std::runtime_error naming the port when it cannot be bound.
  OperatorInput(std::uint16_t port, bool keyboard, behavior::VelocityLimits limits,
                planning::VelocityCommand initial_target);
  ~OperatorInput();
  OperatorInput(const OperatorInput&) = delete;
  OperatorInput& operator=(const OperatorInput&) = delete;

  // Appends the commands received since the last call; never blocks (if the input thread holds
  // the lock, they come at the next call).
  void drain(std::vector<behavior::OperatorCommand>& out);
  // The snapshot `status` answers with; never blocks.
  void publish(const OperatorStatus& status);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace quietstep::hardware
