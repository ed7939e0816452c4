#pragma once
// The Go1 over its low-level UDP interface, behind the same RobotInterface as the
// simulator. read() drains every waiting LowState datagram, keeps the newest valid one
// (by the robot's `tick`) and returns it stamped with its CLOCK_MONOTONIC receive time (when
// read() took it from the socket: within one loop period of its arrival); write() encodes a
// LowCmd and sends it. Neither ever blocks.
//
// A packet is refused (and counted by reason) when it does not decode: wrong size, head,
// level flag, CRC, a non-finite or impossible value. A valid packet whose tick is not newer
// than the newest accepted one arrived out of order: it is counted and never used. Gaps in
// the tick (one cycle = `cycle_period`) count as lost packets; a late packet that fills a
// gap is taken off the lost count again.
#include <array>
#include <cstdint>
#include <limits>
#include <optional>

#include "quietstep/robot/go1/go1_mapping.h"
#include "quietstep/robot/go1/go1_protocol.h"
#include "quietstep/robot/go1/udp_transport.h"
#include "quietstep/robot/robot_interface.h"

namespace quietstep::robot::go1 {

struct Go1RobotConfig {
  UdpConfig udp;                                 // local 0.0.0.0:8090, robot 192.168.123.10:8007
  CrcForm send_crc = CrcForm::kPlain;            // the official library's form (docs/references.md [go1-sdk])
  CrcAccept accept_crc = CrcAccept::kEither;
  double foot_force_scale = kDefaultFootForceScale;  // N per raw count
  double cycle_period = 0.002;                   // s between the robot's states
  double tick_unit = 0.001;                      // s per unit of LowState.tick (ms in SDK 3.8.6)
  double fallback_damping_kd = 2.0;              // sent instead of a command the wire cannot carry

  // Throws std::invalid_argument naming the bad field.
  void validate() const;
};

// Fixed-bin histogram of durations: O(1) per sample, no allocation after construction.
class DurationHistogram {
 public:
  static constexpr double kBin = 1e-5;   // s (10 us)
  static constexpr int kBins = 20000;    // up to 0.2 s; longer ones land in the last bin
  void add(double seconds);
  double percentile(double p) const;     // p in (0, 1]; 0 when empty
  double max() const { return max_; }
  std::uint64_t count() const { return count_; }

 private:
  std::array<std::uint32_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  double max_ = 0.0;
};

struct Go1RobotStats {
  PacketStats packets;              // decoded LowStates: accepted / refused by reason
  std::uint64_t used = 0;           // states returned by read() (the newest of each drain)
  std::uint64_t reordered = 0;      // valid, but older than the newest accepted: not used
  std::uint64_t duplicates = 0;     // the same tick again
  std::uint64_t lost = 0;           // ticks never received (gaps)
  std::uint64_t tick_restarts = 0;  // the robot's clock jumped back (a reboot): accepted
  std::uint64_t commands_sent = 0;
  std::uint64_t command_encode_refused = 0;  // a command the wire cannot carry: damping sent instead
  UdpStats udp;                     // sent, send failures, foreign / oversize datagrams
  double state_age_p50 = 0.0, state_age_p99 = 0.0, state_age_max = 0.0;  // s, at read()
  double receive_interval_p50 = 0.0, receive_interval_p99 = 0.0, receive_interval_max = 0.0;  // s
};

class Go1Robot final : public RobotInterface {
 public:
  // Opens the socket; throws std::runtime_error (bad address, port in use) or
  // std::invalid_argument (bad config field).
  explicit Go1Robot(Go1RobotConfig config);

  // The newest valid state; `time` is its receive time in s since construction. Until a
  // state has arrived: a default sample with time 0 (check hasState()).
  SensorData read() override;
  // Encodes and sends; a command the wire cannot carry (non-finite, |tau| >= 128 N m, a
  // gain out of range) is replaced by damping and counted.
  void write(const LowCommand& command) override;

  double now() const;                   // s since construction, CLOCK_MONOTONIC
  double stateAge(double now) const;    // s since the newest used state arrived; +inf before any
  bool hasState() const { return newest_.has_value(); }
  const LowStatePacket* lastPacket() const { return newest_ ? &newest_->packet : nullptr; }
  double startMonotonic() const { return start_; }  // CLOCK_MONOTONIC s at construction
  Go1RobotStats stats() const;
  std::uint16_t localPort() const { return transport_.localPort(); }

 private:
  struct Received {
    LowStatePacket packet;
    double time = 0.0;  // s since construction
  };
  void accept(const LowStatePacket& packet, double time);
  long cyclesBetween(std::uint32_t from, std::uint32_t to) const;

  Go1RobotConfig config_;
  UdpTransport transport_;
  double start_ = 0.0;
  std::optional<Received> newest_;   // newest accepted
  bool fresh_ = false;               // newest_ arrived after the last read()
  SensorData sample_;                // what read() returns
  std::uint64_t window_ = 0;         // bit k: tick newest - k cycles was received
  double last_receive_time_ = -1.0;
  Go1RobotStats stats_;
  DurationHistogram state_age_, receive_interval_;
};

}  // namespace quietstep::robot::go1
