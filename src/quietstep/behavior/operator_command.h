#pragma once
// The operator's commands as text: one line, one command. The same words come from the
// keyboard of `quietstep robot`, its local command socket and tests:
//
//   start                      leave passive: stand up (once the sensors are verified)
//   go                         walk (also ends a guide-dog pause)
//   stop                       stand still
//   e-stop (or estop)          damping now; terminal until restarted
//   speed VX [VY [YAW_RATE]]   velocity target, m/s, m/s, rad/s (missing ones are 0)
//   status                     report mode, speed and link state
//   quit                       damping for 1 s, then exit
//
// Words are case-insensitive and separated by blanks; anything else is an error whose
// text says what is wrong.
#include <optional>
#include <string>
#include <string_view>

#include "quietstep/behavior/velocity_command.h"

namespace quietstep::behavior {

enum class OperatorAction { kStart, kGo, kStop, kEStop, kSpeed, kStatus, kQuit };
std::string_view toString(OperatorAction action);

struct OperatorCommand {
  OperatorAction action = OperatorAction::kStatus;
  planning::VelocityCommand velocity;  // kSpeed only
};

// A command, or the reason the line is not one (error is "" exactly when command is set).
struct ParsedOperatorCommand {
  std::optional<OperatorCommand> command;
  std::string error;
};

// Parses one line (a trailing "\r\n" is ignored). Speeds beyond `limits` are errors, not clamped.
ParsedOperatorCommand parseOperatorCommand(std::string_view line, const VelocityLimits& limits = {});

// The accepted forms, one per line (for --help and the reply to a bad command).
std::string operatorCommandForms();

}  // namespace quietstep::behavior
