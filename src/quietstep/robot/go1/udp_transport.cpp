#include "quietstep/robot/go1/udp_transport.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

namespace quietstep::robot::go1 {
namespace {

// A flood of foreign datagrams must not hold the control loop: receive() gives up after this many
// and the rest wait for the next call.
constexpr int kMaxDatagramsPerReceive = 256;

std::string describe(const UdpEndpoint& endpoint) { return endpoint.address + ":" + std::to_string(endpoint.port); }

std::string describe(const sockaddr_in& addr) {
  char text[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &addr.sin_addr, text, sizeof text);
  return std::string(text) + ":" + std::to_string(ntohs(addr.sin_port));
}

// The socket address of `endpoint`; throws naming `role` and the text if it is not dotted IPv4.
sockaddr_in toSockaddr(const UdpEndpoint& endpoint, const char* role) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(endpoint.port);
  if (inet_pton(AF_INET, endpoint.address.c_str(), &addr.sin_addr) != 1)
    throw std::runtime_error(std::string("UDP transport: bad ") + role + " address '" + endpoint.address +
                             "' (expected dotted IPv4, e.g. 192.168.123.10)");
  return addr;
}

}  // namespace

UdpTransport::UdpTransport(UdpConfig config) : config_(std::move(config)) {
  const sockaddr_in local = toSockaddr(config_.local, "local");
  setRemote(config_.remote);
  // Non-blocking, and no SO_REUSEADDR: a second controller on the same port must fail loudly.
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0)
    throw std::runtime_error("UDP transport: cannot create a socket for " + describe(config_.local) + ": " +
                             std::strerror(errno));
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("UDP transport: cannot bind " + describe(config_.local) + ": " + std::strerror(err));
  }
  // With port 0 the system chose one; remember the real one.
  sockaddr_in bound{};
  socklen_t length = sizeof bound;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &length) == 0) config_.local.port = ntohs(bound.sin_port);
}

UdpTransport::~UdpTransport() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpTransport::setRemote(const UdpEndpoint& remote) {
  const sockaddr_in addr = toSockaddr(remote, "remote");
  config_.remote = remote;
  remote_addr_ = addr.sin_addr.s_addr;
  remote_port_ = addr.sin_port;
}

bool UdpTransport::send(const std::uint8_t* data, std::size_t size) {
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = remote_addr_;
  to.sin_port = remote_port_;
  const ssize_t sent =
      ::sendto(fd_, data, size, MSG_DONTWAIT | MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  if (sent < 0 || static_cast<std::size_t>(sent) != size) {
    last_error_ = "send to " + describe(config_.remote) + ": " + (sent < 0 ? std::strerror(errno) : "short send");
    ++stats_.send_failed;
    return false;
  }
  ++stats_.sent;
  return true;
}

std::optional<std::size_t> UdpTransport::receive(std::uint8_t* buffer, std::size_t capacity) {
  // Drains foreign and oversize datagrams until one from the peer fits, or the queue is empty.
  for (int attempt = 0; attempt < kMaxDatagramsPerReceive; ++attempt) {
    sockaddr_in from{};
    socklen_t from_length = sizeof from;
    // MSG_TRUNC: the return value is the datagram's real length, even when it did not fit.
    const ssize_t length =
        ::recvfrom(fd_, buffer, capacity, MSG_DONTWAIT | MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &from_length);
    if (length < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)
        last_error_ = "receive on " + describe(config_.local) + ": " + std::strerror(errno);
      return std::nullopt;
    }
    const bool from_peer = from_length >= sizeof from && from.sin_family == AF_INET &&
                           from.sin_addr.s_addr == remote_addr_ && from.sin_port == remote_port_;
    if (!from_peer) {
      ++stats_.foreign_dropped;
      last_error_ = "dropped a datagram from " + describe(from) + " (expected " + describe(config_.remote) + ")";
      continue;
    }
    if (static_cast<std::size_t>(length) > capacity) {
      ++stats_.oversize_dropped;
      last_error_ = "dropped a " + std::to_string(length) + "-byte datagram from " + describe(from) + " (buffer " +
                    std::to_string(capacity) + " bytes)";
      continue;
    }
    ++stats_.received;
    return static_cast<std::size_t>(length);
  }
  return std::nullopt;
}

std::uint16_t UdpTransport::localPort() const { return config_.local.port; }

}  // namespace quietstep::robot::go1
