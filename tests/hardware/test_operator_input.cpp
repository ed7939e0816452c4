// The operator's command socket (hardware/operator_input.h) served on its own thread while a
// "control loop" drains commands and publishes the status, and the robot run's tick log
// (hardware/tick_log.h) written by its background thread: what is sent arrives, in order, and
// every row reaches the file. Both run under the tsan preset (the threads' hand-over).
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "quietstep/hardware/operator_input.h"
#include "quietstep/hardware/tick_log.h"

namespace quietstep::hardware {
namespace {

using behavior::OperatorAction;
using behavior::OperatorCommand;

// A UDP client on loopback that sends lines to `port` and reads one reply per line.
class CommandClient {
 public:
  explicit CommandClient(std::uint16_t port) : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    to_.sin_family = AF_INET;
    to_.sin_port = htons(port);
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  }
  ~CommandClient() { ::close(fd_); }
  std::string send(const std::string& line) {
    ::sendto(fd_, line.data(), line.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_);
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 2000) <= 0) return "(no reply)";
    char buffer[512];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
    return n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : "(empty)";
  }

 private:
  int fd_;
  sockaddr_in to_{};
};

// A free loopback port for the socket (bound and released).
std::uint16_t freePort() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  socklen_t length = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &length);
  ::close(fd);
  return ntohs(a.sin_port);
}

TEST(OperatorInput, CommandsFromTheSocketReachTheLoopInOrderAndStatusIsAnswered) {
  const std::uint16_t port = freePort();
  OperatorInput input(port, false, behavior::VelocityLimits{}, {});
  CommandClient client(port);
  std::vector<OperatorCommand> received;
  std::atomic<bool> done{false};
  // The control loop: drains and publishes every 2 ms, as RobotRun does, while the client talks.
  std::thread loop([&] {
    OperatorStatus status;
    status.mode = behavior::Mode::kStand;
    for (int tick = 0; !done.load() && tick < 5000; ++tick) {
      input.drain(received);
      status.time = 0.002 * tick;
      input.publish(status);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  EXPECT_EQ(client.send("start"), "ok");
  EXPECT_EQ(client.send("speed 0.5 0 0.2"), "ok");
  EXPECT_EQ(client.send("go"), "ok");
  EXPECT_EQ(client.send("speed 9").rfind("error: speed: VX 9 is beyond the limit", 0), 0u) << "limits checked";
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the status has been published
  EXPECT_EQ(client.send("status").rfind("ok mode stand time ", 0), 0u);
  EXPECT_EQ(client.send("stop"), "ok");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  done.store(true);
  loop.join();
  input.drain(received);
  ASSERT_EQ(received.size(), 4u);
  EXPECT_EQ(received[0].action, OperatorAction::kStart);
  EXPECT_EQ(received[1].action, OperatorAction::kSpeed);
  EXPECT_DOUBLE_EQ(received[1].velocity.vx, 0.5);
  EXPECT_DOUBLE_EQ(received[1].velocity.yaw_rate, 0.2);
  EXPECT_EQ(received[2].action, OperatorAction::kGo);
  EXPECT_EQ(received[3].action, OperatorAction::kStop);
}

TEST(OperatorInput, APortInUseIsAClearError) {
  const std::uint16_t port = freePort();
  OperatorInput first(port, false, behavior::VelocityLimits{}, {});
  try {
    OperatorInput second(port, false, behavior::VelocityLimits{}, {});
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(port)), std::string::npos) << e.what();
  }
}

TEST(TickLog, EveryRowReachesTheFileInOrder) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("quietstep_tick_log_" + std::to_string(::getpid()) + ".csv");
  constexpr int kRows = 2345;  // four chunks and a remainder written at the end
  {
    TickLog log(path.string());
    for (int i = 0; i < kRows; ++i) {
      TickRow row{};
      row.time = 0.002 * i;
      row.mode = static_cast<int>(behavior::Mode::kWalk);
      row.vx = static_cast<float>(i);
      log.add(row);
    }
  }
  std::ifstream in(path);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line.rfind("t,monotonic_s,mode,", 0), 0u);
  int rows = 0;
  while (std::getline(in, line)) {
    const std::size_t vx = line.find(",walk,");
    ASSERT_NE(vx, std::string::npos) << line;
    // t, monotonic, mode, state_age, new_state, vx: the sixth field is the row's number.
    std::size_t field = 0, start = 0;
    for (int k = 0; k < 5; ++k) start = line.find(',', start) + 1;
    field = line.find(',', start);
    EXPECT_EQ(std::stoi(line.substr(start, field - start)), rows);
    ++rows;
  }
  EXPECT_EQ(rows, kRows);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace quietstep::hardware
