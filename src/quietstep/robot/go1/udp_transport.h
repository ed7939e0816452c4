#pragma once
// A non-blocking UDP socket bound to a local address and port that talks to one peer.
// Datagrams from any other address or port are dropped (and counted): on the robot's
// network only the leg MCU may drive the controller, and vice versa. Never blocks.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace quietstep::robot::go1 {

struct UdpEndpoint {
  std::string address;  // dotted IPv4, e.g. "192.168.123.10"
  std::uint16_t port = 0;
};

struct UdpConfig {
  UdpEndpoint local{"0.0.0.0", 8090};        // port 0: any free port (tests)
  UdpEndpoint remote{"192.168.123.10", 8007};  // the Go1 leg MCU (docs/references.md [go1-sdk])
};

struct UdpStats {
  std::uint64_t sent = 0;
  std::uint64_t send_failed = 0;       // would block, or an error (errno kept in lastError())
  std::uint64_t received = 0;          // datagrams from the peer
  std::uint64_t foreign_dropped = 0;   // datagrams from anyone else
  std::uint64_t oversize_dropped = 0;  // larger than the caller's buffer
};

class UdpTransport {
 public:
  // Opens and binds the socket. Throws std::runtime_error naming the address, port and the
  // system's reason (bad address text, port in use, ...).
  explicit UdpTransport(UdpConfig config);
  ~UdpTransport();
  UdpTransport(const UdpTransport&) = delete;
  UdpTransport& operator=(const UdpTransport&) = delete;

  // Sends one datagram to the peer; false (counted) if it could not be sent now.
  bool send(const std::uint8_t* data, std::size_t size);
  // The next datagram from the peer, if one is waiting: its size (<= capacity). Skips and
  // counts foreign and oversize datagrams. Returns std::nullopt when nothing is waiting.
  std::optional<std::size_t> receive(std::uint8_t* buffer, std::size_t capacity);
  // Changes the peer (the emulator learns nothing implicitly; it is configured too).
  void setRemote(const UdpEndpoint& remote);

  std::uint16_t localPort() const;  // the bound port (useful with port 0)
  const UdpStats& stats() const { return stats_; }
  const std::string& lastError() const { return last_error_; }

 private:
  int fd_ = -1;
  UdpConfig config_;
  std::uint32_t remote_addr_ = 0;  // network byte order
  std::uint16_t remote_port_ = 0;  // network byte order
  UdpStats stats_;
  std::string last_error_;
};

}  // namespace quietstep::robot::go1
