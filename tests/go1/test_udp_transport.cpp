// The UDP transport on loopback: every socket binds port 0 (tests run in parallel), peers are
// wired up with the ports the system chose.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "quietstep/robot/go1/udp_transport.h"

namespace quietstep::robot::go1 {
namespace {

UdpConfig loopback(std::uint16_t remote_port) { return UdpConfig{{"127.0.0.1", 0}, {"127.0.0.1", remote_port}}; }

// Two transports talking to each other on 127.0.0.1.
struct Pair {
  UdpTransport a{loopback(9)};  // port 9 (discard) until b exists
  UdpTransport b{loopback(a.localPort())};
  Pair() { a.setRemote({"127.0.0.1", b.localPort()}); }
};

// Loopback delivers during sendto, but allow the scheduler some slack (bounded, not a timing check).
std::optional<std::size_t> receiveExpected(UdpTransport& t, std::uint8_t* buffer, std::size_t capacity) {
  for (int attempt = 0; attempt < 2000; ++attempt) {
    if (auto n = t.receive(buffer, capacity)) return n;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return std::nullopt;
}

// A plain socket that is not the configured peer.
class ForeignSocket {
 public:
  explicit ForeignSocket(const char* address) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in local{};
    local.sin_family = AF_INET;
    local.sin_port = 0;
    ::inet_pton(AF_INET, address, &local.sin_addr);
    bound_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof local) == 0;
  }
  ~ForeignSocket() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool bound() const { return bound_; }
  bool sendTo(std::uint16_t port, const std::vector<std::uint8_t>& data) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port);
    ::inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
    return ::sendto(fd_, data.data(), data.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to) ==
           static_cast<ssize_t>(data.size());
  }

 private:
  int fd_ = -1;
  bool bound_ = false;
};

std::string runtimeErrorOf(const UdpConfig& config) {
  try {
    UdpTransport t(config);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(UdpTransport, TwoTransportsExchangeDatagrams) {
  Pair p;
  EXPECT_NE(p.a.localPort(), 0);
  EXPECT_NE(p.b.localPort(), 0);
  const std::vector<std::uint8_t> ping = {1, 2, 3, 4, 5}, pong(807, 0xAA);
  ASSERT_TRUE(p.a.send(ping.data(), ping.size()));
  std::uint8_t buffer[1024];
  auto n = receiveExpected(p.b, buffer, sizeof buffer);
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(std::vector<std::uint8_t>(buffer, buffer + *n), ping);
  ASSERT_TRUE(p.b.send(pong.data(), pong.size()));
  n = receiveExpected(p.a, buffer, sizeof buffer);
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(std::vector<std::uint8_t>(buffer, buffer + *n), pong);
  EXPECT_EQ(p.a.stats().sent, 1u);
  EXPECT_EQ(p.a.stats().received, 1u);
  EXPECT_EQ(p.b.stats().sent, 1u);
  EXPECT_EQ(p.b.stats().received, 1u);
}

TEST(UdpTransport, ReceiveOnAnEmptySocketReturnsNothingAtOnce) {
  Pair p;
  std::uint8_t buffer[64];
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(p.b.receive(buffer, sizeof buffer).has_value());
  EXPECT_EQ(p.b.stats().received, 0u);
  EXPECT_TRUE(p.b.lastError().empty()) << p.b.lastError();
}

TEST(UdpTransport, DatagramsFromAnotherPortAreDroppedAndCounted) {
  Pair p;
  ForeignSocket intruder("127.0.0.1");  // right address, wrong port
  ASSERT_TRUE(intruder.bound());
  ASSERT_TRUE(intruder.sendTo(p.b.localPort(), {9, 9, 9}));
  const std::vector<std::uint8_t> genuine = {7, 7};
  ASSERT_TRUE(p.a.send(genuine.data(), genuine.size()));
  // One queue, in order: the intruder's datagram is skipped, the peer's returned.
  std::uint8_t buffer[64];
  const auto n = receiveExpected(p.b, buffer, sizeof buffer);
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(std::vector<std::uint8_t>(buffer, buffer + *n), genuine);
  EXPECT_EQ(p.b.stats().foreign_dropped, 1u);
  EXPECT_EQ(p.b.stats().received, 1u);
  EXPECT_NE(p.b.lastError().find("127.0.0.1"), std::string::npos) << p.b.lastError();
}

TEST(UdpTransport, DatagramsFromAnotherAddressAreDropped) {
  Pair p;
  ForeignSocket intruder("127.0.0.2");  // Linux routes all of 127/8 to loopback
  if (!intruder.bound()) GTEST_SKIP() << "cannot bind 127.0.0.2 here";
  ASSERT_TRUE(intruder.sendTo(p.b.localPort(), {1}));
  const std::vector<std::uint8_t> genuine = {2};
  ASSERT_TRUE(p.a.send(genuine.data(), genuine.size()));
  std::uint8_t buffer[64];
  const auto n = receiveExpected(p.b, buffer, sizeof buffer);
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(buffer[0], 2);
  EXPECT_EQ(p.b.stats().foreign_dropped, 1u);
}

TEST(UdpTransport, OversizeDatagramsAreDroppedAndCounted) {
  Pair p;
  const std::vector<std::uint8_t> big(100, 1), fits(50, 2);
  ASSERT_TRUE(p.a.send(big.data(), big.size()));
  ASSERT_TRUE(p.a.send(fits.data(), fits.size()));
  std::uint8_t buffer[50];
  const auto n = receiveExpected(p.b, buffer, sizeof buffer);
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(*n, 50u);
  EXPECT_EQ(buffer[0], 2);
  EXPECT_EQ(p.b.stats().oversize_dropped, 1u);
  EXPECT_EQ(p.b.stats().received, 1u);
}

TEST(UdpTransport, AFailedSendIsCountedAndExplained) {
  Pair p;
  const std::vector<std::uint8_t> too_big(70000, 0);  // beyond the largest UDP datagram
  EXPECT_FALSE(p.a.send(too_big.data(), too_big.size()));
  EXPECT_EQ(p.a.stats().send_failed, 1u);
  EXPECT_EQ(p.a.stats().sent, 0u);
  EXPECT_NE(p.a.lastError().find(std::strerror(EMSGSIZE)), std::string::npos) << p.a.lastError();
  EXPECT_NE(p.a.lastError().find("127.0.0.1:" + std::to_string(p.b.localPort())), std::string::npos);
}

TEST(UdpTransport, BadAddressTextIsAClearError) {
  const std::string local = runtimeErrorOf(UdpConfig{{"192.168.1", 0}, {"127.0.0.1", 8007}});
  EXPECT_NE(local.find("local address '192.168.1'"), std::string::npos) << local;
  const std::string remote = runtimeErrorOf(UdpConfig{{"127.0.0.1", 0}, {"robot.local", 8007}});
  EXPECT_NE(remote.find("remote address 'robot.local'"), std::string::npos) << remote;
  UdpTransport t(loopback(8007));
  EXPECT_THROW(t.setRemote({"300.1.2.3", 8007}), std::runtime_error);
}

TEST(UdpTransport, APortInUseIsAClearError) {
  UdpTransport first(loopback(8007));
  const std::uint16_t port = first.localPort();
  const std::string error = runtimeErrorOf(UdpConfig{{"127.0.0.1", port}, {"127.0.0.1", 8007}});
  EXPECT_NE(error.find("127.0.0.1:" + std::to_string(port)), std::string::npos) << error;
  EXPECT_NE(error.find(std::strerror(EADDRINUSE)), std::string::npos) << error;
}

}  // namespace
}  // namespace quietstep::robot::go1
