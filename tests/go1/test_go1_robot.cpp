// Go1Robot, the controller side of the low-level protocol, over real loopback UDP against a
// test socket playing the robot (both bound to port 0: no fixed ports). Newest tick wins;
// stale, duplicate, corrupt, malformed and foreign datagrams are refused and counted; gaps
// count as lost; commands go out encoded as configured.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "quietstep/common/legs.h"
#include "quietstep/robot/go1/go1_robot.h"

namespace quietstep::robot::go1 {
namespace {

// A robot-side socket and a Go1Robot wired to each other on 127.0.0.1.
struct Loopback {
  std::unique_ptr<UdpTransport> robot_side;
  std::unique_ptr<Go1Robot> controller;

  explicit Loopback(Go1RobotConfig config = {}) {
    robot_side = std::make_unique<UdpTransport>(UdpConfig{{"127.0.0.1", 0}, {"127.0.0.1", 9}});
    config.udp.local = {"127.0.0.1", 0};
    config.udp.remote = {"127.0.0.1", robot_side->localPort()};
    controller = std::make_unique<Go1Robot>(config);
    robot_side->setRemote({"127.0.0.1", controller->localPort()});
  }

  // A valid state whose FR hip angle is `marker` (to tell packets apart).
  static LowStateBytes state(std::uint32_t tick, float marker) {
    LowStatePacket p;
    p.tick = tick;
    p.motors[jointIndex(Leg::FR, JointRole::Hip)].q = marker;
    p.foot_force = {100, 200, 300, 400};
    LowStateBytes bytes{};
    EXPECT_EQ(encodeLowState(p, CrcForm::kPlain, bytes), PacketError::kNone);
    return bytes;
  }
  void send(const std::uint8_t* data, std::size_t size) { ASSERT_TRUE(robot_side->send(data, size)); }
  void sendState(std::uint32_t tick, float marker) {
    const LowStateBytes b = state(tick, marker);
    send(b.data(), b.size());
  }
  // Reads until `datagrams` have been seen by the back-end (loopback delivery is immediate in
  // practice; the wait only guards against a slow scheduler) and returns the last sample.
  SensorData readAll(std::uint64_t datagrams) {
    SensorData s = controller->read();
    for (int i = 0; i < 1000 && seen() < datagrams; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      s = controller->read();
    }
    EXPECT_EQ(seen(), datagrams);
    return s;
  }
  std::uint64_t seen() const {
    const Go1RobotStats s = controller->stats();
    return s.packets.accepted + s.packets.refusedTotal() + s.udp.foreign_dropped + s.udp.oversize_dropped;
  }
};

double frHip(const SensorData& s) { return s.q[jointIndex(Leg::FR, JointRole::Hip)]; }
std::uint64_t refused(const Go1RobotStats& s, PacketError e) { return s.packets.refused[static_cast<int>(e)]; }

TEST(Go1Robot, BeforeAnyStateThereIsNoSampleAndTheAgeIsInfinite) {
  Loopback link;
  EXPECT_FALSE(link.controller->hasState());
  EXPECT_EQ(link.controller->read().time, 0.0);
  EXPECT_TRUE(std::isinf(link.controller->stateAge(link.controller->now())));
  EXPECT_EQ(link.controller->lastPacket(), nullptr);
}

TEST(Go1Robot, NewestTickWinsAndIsStampedWithItsReceiveTime) {
  Loopback link;
  const double before = link.controller->now();
  link.sendState(2, 0.1f);
  link.sendState(4, 0.2f);
  link.sendState(6, 0.3f);
  const SensorData s = link.readAll(3);
  const double after = link.controller->now();
  EXPECT_FLOAT_EQ(frHip(s), 0.3f);
  EXPECT_EQ(link.controller->lastPacket()->tick, 6u);
  EXPECT_GE(s.time, before);
  EXPECT_LE(s.time, after);
  EXPECT_GE(link.controller->stateAge(after), 0.0);
  EXPECT_LE(link.controller->stateAge(after), after - before);
  EXPECT_DOUBLE_EQ(s.foot_force[legIndex(Leg::RL)], 400 * kDefaultFootForceScale);
  const Go1RobotStats st = link.controller->stats();
  EXPECT_EQ(st.packets.accepted, 3u);
  EXPECT_EQ(st.lost, 0u);
  EXPECT_EQ(st.reordered, 0u);
}

TEST(Go1Robot, AnOlderTickIsReorderedNotUsedAndFillsItsGap) {
  Loopback link;
  link.sendState(100, 1.0f);
  link.sendState(106, 3.0f);  // ticks 102 and 104 missing: two lost so far
  SensorData s = link.readAll(2);
  EXPECT_FLOAT_EQ(frHip(s), 3.0f);
  EXPECT_EQ(link.controller->stats().lost, 2u);

  link.sendState(102, 2.0f);  // late: valid, older than the newest
  s = link.readAll(3);
  EXPECT_FLOAT_EQ(frHip(s), 3.0f);  // not used
  Go1RobotStats st = link.controller->stats();
  EXPECT_EQ(st.reordered, 1u);
  EXPECT_EQ(st.lost, 1u);  // 102 arrived after all; 104 is still missing
  EXPECT_EQ(st.packets.accepted, 3u);

  link.sendState(106, 9.0f);  // the same tick again
  link.sendState(102, 9.0f);
  s = link.readAll(5);
  EXPECT_FLOAT_EQ(frHip(s), 3.0f);
  st = link.controller->stats();
  EXPECT_EQ(st.duplicates, 2u);
  EXPECT_EQ(st.reordered, 1u);
  EXPECT_EQ(st.lost, 1u);
}

TEST(Go1Robot, LostPacketsAreTheGapsInTheTick) {
  Loopback link;
  for (std::uint32_t tick : {2u, 4u, 10u, 12u, 40u}) link.sendState(tick, static_cast<float>(tick) * 0.01f);
  link.readAll(5);
  const Go1RobotStats st = link.controller->stats();
  EXPECT_EQ(st.lost, 2u + 13u);  // 6, 8; 14..38
  EXPECT_EQ(st.packets.accepted, 5u);
  EXPECT_EQ(link.controller->lastPacket()->tick, 40u);
}

TEST(Go1Robot, TheTickWrapsAroundAndARestartIsAccepted) {
  Loopback link;
  link.sendState(0xFFFFFFFEu, 0.1f);
  link.sendState(0u, 0.2f);  // two ms later across the u32 wrap
  SensorData s = link.readAll(2);
  EXPECT_FLOAT_EQ(frHip(s), 0.2f);
  EXPECT_EQ(link.controller->stats().lost, 0u);

  link.sendState(4000000u, 0.3f);
  link.sendState(2u, 0.4f);  // far behind: the robot restarted its clock
  s = link.readAll(4);
  EXPECT_FLOAT_EQ(frHip(s), 0.4f);
  EXPECT_EQ(link.controller->stats().tick_restarts, 1u);
}

TEST(Go1Robot, CorruptMalformedAndForeignDatagramsAreRefusedByReason) {
  Loopback link;
  link.sendState(10, 0.5f);
  LowStateBytes corrupt = Loopback::state(12, 7.0f);
  corrupt[200] ^= 0x10;
  link.send(corrupt.data(), corrupt.size());
  LowStateBytes head = Loopback::state(14, 7.0f);
  head[0] = 0x00;
  link.send(head.data(), head.size());
  const LowStateBytes good = Loopback::state(16, 7.0f);
  link.send(good.data(), good.size() - 1);  // short
  std::vector<std::uint8_t> long_packet(good.begin(), good.end());
  long_packet.push_back(0);
  link.send(long_packet.data(), long_packet.size());
  LowCmdBytes command{};
  ASSERT_EQ(encodeLowCmd(LowCmdPacket{}, CrcForm::kPlain, command), PacketError::kNone);
  link.send(command.data(), command.size());  // a command is not a state
  UdpTransport stranger(UdpConfig{{"127.0.0.1", 0}, {"127.0.0.1", link.controller->localPort()}});
  const LowStateBytes foreign = Loopback::state(18, 7.0f);
  ASSERT_TRUE(stranger.send(foreign.data(), foreign.size()));

  const SensorData s = link.readAll(7);
  EXPECT_FLOAT_EQ(frHip(s), 0.5f);  // only the first one was ever used
  const Go1RobotStats st = link.controller->stats();
  EXPECT_EQ(st.packets.accepted, 1u);
  EXPECT_EQ(refused(st, PacketError::kBadCrc), 1u);
  EXPECT_EQ(refused(st, PacketError::kBadHead), 1u);
  EXPECT_EQ(refused(st, PacketError::kWrongSize), 3u);  // short, long, the command's 614 bytes
  EXPECT_EQ(st.udp.foreign_dropped, 1u);
  EXPECT_EQ(st.lost, 0u);  // refused packets never touch the tick bookkeeping
}

TEST(Go1Robot, ObfuscatedStatesAreAcceptedOnlyWhenConfigured) {
  for (CrcAccept accept : {CrcAccept::kPlain, CrcAccept::kEither}) {
    Go1RobotConfig config;
    config.accept_crc = accept;
    Loopback link(config);
    LowStatePacket p;
    p.tick = 8;
    LowStateBytes bytes{};
    ASSERT_EQ(encodeLowState(p, CrcForm::kObfuscated, bytes), PacketError::kNone);
    link.send(bytes.data(), bytes.size());
    link.readAll(1);
    EXPECT_EQ(link.controller->hasState(), accept == CrcAccept::kEither);
  }
}

TEST(Go1Robot, WriteSendsTheEncodedCommandInTheConfiguredCrcForm) {
  for (CrcForm form : {CrcForm::kPlain, CrcForm::kObfuscated}) {
    Go1RobotConfig config;
    config.send_crc = form;
    Loopback link(config);
    LowCommand c = LowCommand::damping(1.5);
    c.joints[jointIndex(Leg::RR, JointRole::Calf)] = JointCommand{-1.6, 0.0, 2.5, 40.0, 1.0};
    link.controller->write(c);
    std::array<std::uint8_t, 1500> buffer{};
    std::optional<std::size_t> size;
    for (int i = 0; i < 1000 && !size; ++i) {
      size = link.robot_side->receive(buffer.data(), buffer.size());
      if (!size) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_TRUE(size.has_value());
    ASSERT_EQ(*size, kLowCmdSize);
    LowCmdPacket p;
    const CrcAccept expect = form == CrcForm::kPlain ? CrcAccept::kPlain : CrcAccept::kObfuscated;
    const CrcAccept other = form == CrcForm::kPlain ? CrcAccept::kObfuscated : CrcAccept::kPlain;
    EXPECT_EQ(decodeLowCmd(buffer.data(), *size, other, p), PacketError::kBadCrc);
    ASSERT_EQ(decodeLowCmd(buffer.data(), *size, expect, p), PacketError::kNone);
    const MotorCommand& m = p.motors[jointIndex(Leg::RR, JointRole::Calf)];
    EXPECT_EQ(m.mode, kModeServo);
    EXPECT_FLOAT_EQ(m.q, -1.6f);
    EXPECT_FLOAT_EQ(m.tau, 2.5f);
    EXPECT_FLOAT_EQ(m.kp, 40.0f);
    EXPECT_FLOAT_EQ(m.kd, 1.0f);
    EXPECT_FLOAT_EQ(p.motors[jointIndex(Leg::FR, JointRole::Hip)].kd, 1.5f);
    EXPECT_EQ(link.controller->stats().commands_sent, 1u);
  }
}

TEST(Go1Robot, ACommandTheWireCannotCarryBecomesDamping) {
  Go1RobotConfig config;
  config.fallback_damping_kd = 3.0;
  Loopback link(config);
  LowCommand c = LowCommand::damping(1.0);
  c.joints[4].tau_ff = std::numeric_limits<double>::quiet_NaN();
  link.controller->write(c);
  c.joints[4].tau_ff = 200.0;  // beyond the int16 x 1/256 range
  link.controller->write(c);
  for (int n = 0; n < 2; ++n) {
    std::array<std::uint8_t, 1500> buffer{};
    std::optional<std::size_t> size;
    for (int i = 0; i < 1000 && !size; ++i) {
      size = link.robot_side->receive(buffer.data(), buffer.size());
      if (!size) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_TRUE(size.has_value());
    LowCmdPacket p;
    ASSERT_EQ(decodeLowCmd(buffer.data(), *size, CrcAccept::kPlain, p), PacketError::kNone);
    for (int i = 0; i < kNumJoints; ++i) {
      EXPECT_EQ(p.motors[i].kp, 0.0f);
      EXPECT_EQ(p.motors[i].tau, 0.0f);
      EXPECT_EQ(p.motors[i].kd, 3.0f);
    }
  }
  EXPECT_EQ(link.controller->stats().command_encode_refused, 2u);
}

TEST(Go1Robot, StatisticsOfAgeAndIntervalsAreOrdered) {
  Loopback link;
  for (std::uint32_t tick = 2; tick <= 40; tick += 2) {
    link.sendState(tick, 0.0f);
    link.readAll(tick / 2);
  }
  const Go1RobotStats st = link.controller->stats();
  EXPECT_EQ(st.used, 20u);
  EXPECT_GE(st.state_age_p50, 0.0);
  EXPECT_LE(st.state_age_p50, st.state_age_p99);
  EXPECT_LE(st.state_age_p99, st.state_age_max);
  EXPECT_LE(st.receive_interval_p50, st.receive_interval_p99);
  EXPECT_LE(st.receive_interval_p99, st.receive_interval_max);
  EXPECT_GT(st.receive_interval_max, 0.0);
}

TEST(Go1Robot, BadConfigurationNamesTheField) {
  const auto message = [](Go1RobotConfig c) {
    c.udp.local = {"127.0.0.1", 0};
    try {
      Go1Robot robot(c);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Go1RobotConfig c;
  c.foot_force_scale = 0.0;
  EXPECT_NE(message(c).find("foot_force_scale"), std::string::npos);
  c = {};
  c.foot_force_scale = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message(c).find("foot_force_scale"), std::string::npos);
  c = {};
  c.cycle_period = -1.0;
  EXPECT_NE(message(c).find("cycle_period"), std::string::npos);
  c = {};
  c.tick_unit = 0.0;
  EXPECT_NE(message(c).find("tick_unit"), std::string::npos);
  c = {};
  c.udp.remote.address = "robot.local";
  EXPECT_NE(message(c).find("robot.local"), std::string::npos);
}

TEST(DurationHistogram, PercentilesOfKnownSamples) {
  auto h = std::make_unique<DurationHistogram>();
  EXPECT_EQ(h->percentile(0.5), 0.0);
  for (int ms = 1; ms <= 100; ++ms) h->add(1e-3 * ms);
  EXPECT_EQ(h->count(), 100u);
  // Nearest rank: the 50th and 99th of 1..100 ms, to within one 10 us bin.
  EXPECT_NEAR(h->percentile(0.5), 0.050, DurationHistogram::kBin + 1e-12);
  EXPECT_NEAR(h->percentile(0.99), 0.099, DurationHistogram::kBin + 1e-12);
  EXPECT_DOUBLE_EQ(h->max(), 0.100);
  EXPECT_DOUBLE_EQ(h->percentile(1.0), 0.100);
  h->add(5.0);  // beyond the last bin: still the exact maximum
  EXPECT_DOUBLE_EQ(h->max(), 5.0);
  EXPECT_DOUBLE_EQ(h->percentile(1.0), 5.0);
  h->add(std::numeric_limits<double>::quiet_NaN());  // ignored
  EXPECT_EQ(h->count(), 101u);
}

}  // namespace
}  // namespace quietstep::robot::go1
