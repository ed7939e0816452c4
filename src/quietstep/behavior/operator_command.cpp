#include "quietstep/behavior/operator_command.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

namespace quietstep::behavior {

namespace {

constexpr const char* kOneOf = "(one of: start, go, stop, e-stop, speed VX [VY [YAW_RATE]], status, quit)";

std::vector<std::string> splitWords(std::string_view line) {
  std::vector<std::string> words;
  std::string word;
  for (char c : line) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      if (!word.empty()) words.push_back(std::move(word));
      word.clear();
    } else {
      word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
  }
  if (!word.empty()) words.push_back(std::move(word));
  return words;
}

ParsedOperatorCommand failure(std::string error) { return {std::nullopt, std::move(error)}; }
ParsedOperatorCommand success(OperatorAction action, planning::VelocityCommand velocity = {}) {
  return {OperatorCommand{action, velocity}, ""};
}

// A finite number, the whole word; nullopt otherwise.
std::optional<double> parseNumber(const std::string& word) {
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(word.c_str(), &end);
  if (end == word.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::string format(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

ParsedOperatorCommand parseSpeed(const std::vector<std::string>& words, const VelocityLimits& limits) {
  if (words.size() < 2 || words.size() > 4)
    return failure("speed takes 1 to 3 numbers: speed VX [VY [YAW_RATE]] (m/s, m/s, rad/s)");
  struct Component {
    const char* name;
    double limit;
    const char* unit;
  };
  const Component components[3] = {{"VX", limits.max_vx, "m/s"}, {"VY", limits.max_vy, "m/s"},
                                   {"YAW_RATE", limits.max_yaw_rate, "rad/s"}};
  double values[3] = {0.0, 0.0, 0.0};
  for (std::size_t k = 1; k < words.size(); ++k) {
    const Component& c = components[k - 1];
    const std::optional<double> value = parseNumber(words[k]);
    if (!value) return failure(std::string("speed: ") + c.name + " '" + words[k] + "' is not a finite number");
    if (std::abs(*value) > c.limit)
      return failure(std::string("speed: ") + c.name + " " + words[k] + " is beyond the limit +-" + format(c.limit) +
                     " " + c.unit);
    values[k - 1] = *value;
  }
  return success(OperatorAction::kSpeed, planning::VelocityCommand{values[0], values[1], values[2]});
}

}  // namespace

std::string_view toString(OperatorAction action) {
  switch (action) {
    case OperatorAction::kStart: return "start";
    case OperatorAction::kGo: return "go";
    case OperatorAction::kStop: return "stop";
    case OperatorAction::kEStop: return "e-stop";
    case OperatorAction::kSpeed: return "speed";
    case OperatorAction::kStatus: return "status";
    case OperatorAction::kQuit: return "quit";
  }
  return "unknown";
}

ParsedOperatorCommand parseOperatorCommand(std::string_view line, const VelocityLimits& limits) {
  const std::vector<std::string> words = splitWords(line);
  if (words.empty()) return failure(std::string("empty command ") + kOneOf);
  const std::string& verb = words.front();
  if (verb == "speed") return parseSpeed(words, limits);
  struct Simple {
    const char* word;
    OperatorAction action;
  };
  for (const Simple& s : {Simple{"start", OperatorAction::kStart}, Simple{"go", OperatorAction::kGo},
                          Simple{"stop", OperatorAction::kStop}, Simple{"e-stop", OperatorAction::kEStop},
                          Simple{"estop", OperatorAction::kEStop}, Simple{"status", OperatorAction::kStatus},
                          Simple{"quit", OperatorAction::kQuit}}) {
    if (verb != s.word) continue;
    if (words.size() > 1) return failure(verb + " takes no arguments (got '" + words[1] + "')");
    return success(s.action);
  }
  return failure("unknown command '" + verb + "' " + kOneOf);
}

std::string operatorCommandForms() {
  return "start                      stand up (once the sensors are verified)\n"
         "go                         walk\n"
         "stop                       stand still\n"
         "e-stop                     damping now (terminal)\n"
         "speed VX [VY [YAW_RATE]]   velocity target, m/s m/s rad/s\n"
         "status                     mode, speed, link state\n"
         "quit                       damping for 1 s, then exit\n";
}

}  // namespace quietstep::behavior
