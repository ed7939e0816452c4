#include "quietstep/hardware/operator_input.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace quietstep::hardware {

using behavior::OperatorAction;
using behavior::OperatorCommand;

namespace {

constexpr double kKeySpeedStep = 0.1;  // m/s per arrow key
constexpr double kKeyYawStep = 0.1;    // rad/s per arrow key
constexpr int kPollMs = 50;            // the thread's wake-up to notice shutdown

// Restores the terminal on destruction; keys arrive one by one without echo (Ctrl-C still signals).
class RawTerminal {
 public:
  RawTerminal() {
    if (tcgetattr(STDIN_FILENO, &saved_) != 0) return;
    termios raw = saved_;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    active_ = tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
  }
  ~RawTerminal() {
    if (active_) tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  RawTerminal(const RawTerminal&) = delete;
  RawTerminal& operator=(const RawTerminal&) = delete;

 private:
  termios saved_{};
  bool active_ = false;
};

}  // namespace

class OperatorInput::Impl {
 public:
  Impl(std::uint16_t port, bool keyboard, behavior::VelocityLimits limits, planning::VelocityCommand initial_target)
      : limits_(limits), key_target_(initial_target) {
    if (port != 0) openSocket(port);
    if (keyboard) terminal_.emplace();
    keyboard_ = keyboard;
    thread_ = std::thread([this] { loop(); });
  }
  ~Impl() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
  }
  // The commands received since the last call; never blocks (a busy lock waits for the next tick).
  void drain(std::vector<OperatorCommand>& out) {
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return;
    out.insert(out.end(), pending_.begin(), pending_.end());
    pending_.clear();
  }
  // Called by the control loop; never blocks.
  void publish(const OperatorStatus& status) {
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (lock.owns_lock()) status_ = status;
  }

 private:
  void openSocket(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      const std::string reason = std::strerror(errno);
      if (fd_ >= 0) ::close(fd_);
      fd_ = -1;
      throw std::runtime_error("robot: cannot bind the command socket 127.0.0.1:" + std::to_string(port) + ": " +
                               reason + " (choose another --command-port, or 0 for none)");
    }
  }

  void loop() {
    while (!stop_.load()) {
      pollfd fds[2];
      int n = 0;
      if (fd_ >= 0) fds[n++] = {fd_, POLLIN, 0};
      if (keyboard_) fds[n++] = {STDIN_FILENO, POLLIN, 0};
      if (n == 0) return;
      if (::poll(fds, n, kPollMs) <= 0) continue;
      if (fd_ >= 0 && (fds[0].revents & POLLIN)) serveSocket();
      if (!keyboard_) continue;
      const short keys = fds[n - 1].revents;
      if (keys & POLLIN)
        readKeys();
      else if (keys & (POLLHUP | POLLERR | POLLNVAL))
        keyboard_ = false;  // the terminal went away
    }
  }

  // Accepts a parsed command; returns the reply text.
  std::string handle(const behavior::ParsedOperatorCommand& parsed) {
    if (!parsed.command) return "error: " + parsed.error;
    std::lock_guard<std::mutex> lock(mutex_);
    if (parsed.command->action == OperatorAction::kStatus) return "ok " + statusText(status_);
    pending_.push_back(*parsed.command);
    return "ok";
  }

  void serveSocket() {
    char buffer[1024];
    sockaddr_in from{};
    socklen_t from_length = sizeof from;
    const ssize_t size = ::recvfrom(fd_, buffer, sizeof buffer, 0, reinterpret_cast<sockaddr*>(&from), &from_length);
    if (size <= 0) return;
    std::istringstream lines(std::string(buffer, static_cast<std::size_t>(size)));
    std::string line;
    while (std::getline(lines, line)) {
      const std::string reply = handle(behavior::parseOperatorCommand(line, limits_));
      ::sendto(fd_, reply.data(), reply.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&from), from_length);
    }
  }

  void readKeys() {
    char keys[64];
    const ssize_t n = ::read(STDIN_FILENO, keys, sizeof keys);
    if (n == 0) keyboard_ = false;  // end of input
    for (ssize_t i = 0; i < n; ++i) {
      const std::optional<std::string> line = keyLine(keys[i]);
      if (!line) continue;
      const std::string reply = handle(behavior::parseOperatorCommand(*line, limits_));
      if (reply != "ok")
        std::printf("%s\n", reply.c_str());
      else
        std::printf("> %s\n", line->c_str());
      std::fflush(stdout);
    }
  }

  // One key (arrow keys arrive as ESC [ A..D) as a command line, or nothing.
  std::optional<std::string> keyLine(char key) {
    if (escape_ == 1) {
      escape_ = key == '[' ? 2 : 0;
      return std::nullopt;
    }
    if (escape_ == 2) {
      escape_ = 0;
      if (key == 'A')
        key_target_.vx = std::min(key_target_.vx + kKeySpeedStep, limits_.max_vx);
      else if (key == 'B')
        key_target_.vx = std::max(key_target_.vx - kKeySpeedStep, -limits_.max_vx);
      else if (key == 'D')
        key_target_.yaw_rate = std::min(key_target_.yaw_rate + kKeyYawStep, limits_.max_yaw_rate);
      else if (key == 'C')
        key_target_.yaw_rate = std::max(key_target_.yaw_rate - kKeyYawStep, -limits_.max_yaw_rate);
      else
        return std::nullopt;
      return speedLine();
    }
    switch (key) {
      case 27: escape_ = 1; return std::nullopt;
      case 's': return "start";
      case 'g': return "go";
      case ' ': return "stop";
      case 'e': return "e-stop";
      case 'i': return "status";
      case 'q': return "quit";
      case '0': key_target_ = {}; return speedLine();
      default: return std::nullopt;
    }
  }
  std::string speedLine() const {
    std::ostringstream s;
    s << std::fixed << std::setprecision(2) << "speed " << key_target_.vx << ' ' << key_target_.vy << ' '
      << key_target_.yaw_rate;
    return s.str();
  }

  behavior::VelocityLimits limits_;
  planning::VelocityCommand key_target_;
  int escape_ = 0;  // 1: ESC seen, 2: ESC [ seen
  int fd_ = -1;
  bool keyboard_ = false;
  std::optional<RawTerminal> terminal_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;  // guards pending_ and status_
  std::vector<OperatorCommand> pending_;
  OperatorStatus status_;
  std::thread thread_;
};

std::string statusText(const OperatorStatus& s) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << "mode " << behavior::toString(s.mode) << " time " << s.time << " target "
      << std::setprecision(2) << s.target.vx << ' ' << s.target.vy << ' ' << s.target.yaw_rate << " state_age_ms "
      << std::setprecision(1) << 1e3 * s.state_age << " lost " << s.lost << " trip " << s.trip;
  return out.str();
}

OperatorInput::OperatorInput(std::uint16_t port, bool keyboard, behavior::VelocityLimits limits,
                             planning::VelocityCommand initial_target)
    : impl_(std::make_unique<Impl>(port, keyboard, limits, initial_target)) {}
OperatorInput::~OperatorInput() = default;
void OperatorInput::drain(std::vector<OperatorCommand>& out) { impl_->drain(out); }
void OperatorInput::publish(const OperatorStatus& status) { impl_->publish(status); }

}  // namespace quietstep::hardware
