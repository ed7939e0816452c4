#pragma once
// Shared by the Go1 protocol tests: an independent CRC reference, little-endian byte writers
// that do not use the codec, sample packets with every field set, and field-by-field
// comparisons.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "quietstep/robot/go1/go1_protocol.h"

namespace quietstep::robot::go1::test {

// CRC-32/MPEG-2 over bytes, bit by bit, straight from the definition (poly 0x04C11DB7, init
// 0xFFFFFFFF, MSB first, no reflection, no final XOR). The codec uses a table; this does not.
inline std::uint32_t referenceCrcBytes(const std::vector<std::uint8_t>& bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::uint8_t byte : bytes) {
    for (int bit = 7; bit >= 0; --bit) {
      const bool top = (crc >> 31) != 0;
      const bool in = ((byte >> bit) & 1u) != 0;
      crc <<= 1;
      if (top != in) crc ^= 0x04C11DB7u;
    }
  }
  return crc;
}

// The word-wise CRC (docs/references.md [go1-sdk]) expressed with the byte-wise reference: feeding a little-endian
// u32 from bit 31 down is feeding its bytes in big-endian order.
inline std::uint32_t referenceCrcWords(const std::uint8_t* data, std::size_t num_words) {
  std::vector<std::uint8_t> big_endian;
  for (std::size_t w = 0; w < num_words; ++w)
    for (int b = 3; b >= 0; --b) big_endian.push_back(data[4 * w + b]);
  return referenceCrcBytes(big_endian);
}

// Little-endian writers for hand-built packets.
inline void setU16(std::uint8_t* buf, std::size_t at, std::uint16_t v) {
  buf[at] = static_cast<std::uint8_t>(v & 0xFF);
  buf[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
inline void setU32(std::uint8_t* buf, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) buf[at + i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}
inline std::uint32_t floatBits(float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, 4);
  return bits;
}
inline void setF32(std::uint8_t* buf, std::size_t at, float v) { setU32(buf, at, floatBits(v)); }

// Recomputes the CRC of a hand-built or edited packet with the reference and stores it at
// `crc_at` in the plain form (little-endian) or the obfuscated one ([b1, b2, b3, b0] of crc ^ magic).
inline void sealPlain(std::uint8_t* buf, std::size_t size, std::size_t crc_at) {
  setU32(buf, crc_at, referenceCrcWords(buf, size / 4 - 1));
}
inline void sealObfuscated(std::uint8_t* buf, std::size_t size, std::size_t crc_at) {
  const std::uint32_t x = referenceCrcWords(buf, size / 4 - 1) ^ 0xEDCAB9DEu;
  const std::uint8_t b[4] = {static_cast<std::uint8_t>(x & 0xFF), static_cast<std::uint8_t>((x >> 8) & 0xFF),
                             static_cast<std::uint8_t>((x >> 16) & 0xFF), static_cast<std::uint8_t>(x >> 24)};
  buf[crc_at] = b[1];
  buf[crc_at + 1] = b[2];
  buf[crc_at + 2] = b[3];
  buf[crc_at + 3] = b[0];
}

// trunc(value * scale) / scale, written with an integer conversion (rounds toward zero).
inline float truncatedFixed(float value, double scale) {
  return static_cast<float>(static_cast<long>(static_cast<double>(value) * scale) / scale);
}

// A command with every field set to a distinct value, most of them not multiples of the
// fixed-point steps (so the truncation shows).
inline LowCmdPacket sampleLowCmd() {
  LowCmdPacket p;
  p.frame_reserve = 0x5A;
  p.sn = {0x01020304u, 0xA0B0C0D0u};
  p.version = {0x11121314u, 0x21222324u};
  p.bandwidth = 0x3AC0;
  for (int i = 0; i < kMotorSlots; ++i) {
    MotorCommand& m = p.motors[i];
    m.mode = (i % 3 == 2) ? kModeDamping : kModeServo;
    m.q = -1.0f + 0.173f * static_cast<float>(i);
    m.dq = 0.51f * static_cast<float>(i) - 3.0f;
    m.tau = -20.003f + 2.317f * static_cast<float>(i);
    m.kp = 1.7f * static_cast<float>(i) + 0.011f;
    m.kd = 0.331f * static_cast<float>(i);
  }
  p.motors[19].q = 2.146e9f;   // PosStopF
  p.motors[19].dq = 16000.0f;  // VelStopF
  p.bms = {0xA5, 0x01, 0x02, 0x03};
  for (int i = 0; i < 40; ++i) p.wireless_remote[i] = static_cast<std::uint8_t>(7 * i + 1);
  p.reserve = 0xDEADBEEFu;
  return p;
}

inline LowStatePacket sampleLowState() {
  LowStatePacket p;
  p.frame_reserve = 0x33;
  p.sn = {0x0A0B0C0Du, 0x01010101u};
  p.version = {0x00030008u, 0x00000006u};
  p.bandwidth = 0x1234;
  const double qn = std::sqrt(0.9 * 0.9 + 0.1 * 0.1 + 0.2 * 0.2 + 0.3 * 0.3);
  p.imu.quaternion = {static_cast<float>(0.9 / qn), static_cast<float>(0.1 / qn), static_cast<float>(-0.2 / qn),
                      static_cast<float>(0.3 / qn)};
  p.imu.gyroscope = {0.11f, -0.22f, 0.33f};
  p.imu.accelerometer = {0.4f, -0.5f, 9.79f};
  p.imu.rpy = {0.05f, -0.4f, 3.1f};
  p.imu.temperature = -7;
  for (int i = 0; i < kMotorSlots; ++i) {
    MotorState& m = p.motors[i];
    m.mode = (i % 2) ? kModeServo : kModeDamping;
    m.q = -2.0f + 0.2113f * static_cast<float>(i);
    m.dq = 1.5f * static_cast<float>(i) - 10.0f;
    m.ddq = -100.0f + 17.0f * static_cast<float>(i);
    m.tau_est = -10.003f + 1.377f * static_cast<float>(i);
    m.q_raw = 0.01f * static_cast<float>(i);
    m.dq_raw = -0.02f * static_cast<float>(i);
    m.ddq_raw = 3.0f * static_cast<float>(i) - 20.0f;
    m.temperature = static_cast<std::int8_t>(30 + i);
  }
  p.motors[4].ddq = 12.7f;       // truncates to 12
  p.motors[5].ddq_raw = -12.7f;  // truncates to -12 (toward zero)
  p.bms.version_h = 1;
  p.bms.version_l = 2;
  p.bms.status = 3;
  p.bms.soc = 87;
  p.bms.current_ma = -1234;
  p.bms.cycle = 345;
  p.bms.bq_ntc = {25, -3};
  p.bms.mcu_ntc = {40, 41};
  for (int i = 0; i < 10; ++i) p.bms.cell_voltage_mv[i] = static_cast<std::uint16_t>(3700 + 10 * i);
  p.foot_force = {10, -20, 300, 4000};
  p.foot_force_est = {1, 2, 3, -4};
  p.tick = 123456789u;
  for (int i = 0; i < 40; ++i) p.wireless_remote[i] = static_cast<std::uint8_t>(200 - 3 * i);
  p.reserve = 0xCAFEF00Du;
  return p;
}

// Field-by-field equality (exact: the codec must reproduce every value bit for bit).
inline void expectSameCommand(const LowCmdPacket& a, const LowCmdPacket& b) {
  EXPECT_EQ(a.level_flag, b.level_flag);
  EXPECT_EQ(a.frame_reserve, b.frame_reserve);
  EXPECT_EQ(a.sn, b.sn);
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.bandwidth, b.bandwidth);
  for (int i = 0; i < kMotorSlots; ++i) {
    SCOPED_TRACE("motor slot " + std::to_string(i));
    EXPECT_EQ(a.motors[i].mode, b.motors[i].mode);
    EXPECT_EQ(a.motors[i].q, b.motors[i].q);
    EXPECT_EQ(a.motors[i].dq, b.motors[i].dq);
    EXPECT_EQ(a.motors[i].tau, b.motors[i].tau);
    EXPECT_EQ(a.motors[i].kp, b.motors[i].kp);
    EXPECT_EQ(a.motors[i].kd, b.motors[i].kd);
  }
  EXPECT_EQ(a.bms, b.bms);
  EXPECT_EQ(a.wireless_remote, b.wireless_remote);
  EXPECT_EQ(a.reserve, b.reserve);
}

inline void expectSameState(const LowStatePacket& a, const LowStatePacket& b) {
  EXPECT_EQ(a.level_flag, b.level_flag);
  EXPECT_EQ(a.frame_reserve, b.frame_reserve);
  EXPECT_EQ(a.sn, b.sn);
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.bandwidth, b.bandwidth);
  EXPECT_EQ(a.imu.quaternion, b.imu.quaternion);
  EXPECT_EQ(a.imu.gyroscope, b.imu.gyroscope);
  EXPECT_EQ(a.imu.accelerometer, b.imu.accelerometer);
  EXPECT_EQ(a.imu.rpy, b.imu.rpy);
  EXPECT_EQ(a.imu.temperature, b.imu.temperature);
  for (int i = 0; i < kMotorSlots; ++i) {
    SCOPED_TRACE("motor slot " + std::to_string(i));
    const MotorState &x = a.motors[i], &y = b.motors[i];
    EXPECT_EQ(x.mode, y.mode);
    EXPECT_EQ(x.q, y.q);
    EXPECT_EQ(x.dq, y.dq);
    EXPECT_EQ(x.ddq, y.ddq);
    EXPECT_EQ(x.tau_est, y.tau_est);
    EXPECT_EQ(x.q_raw, y.q_raw);
    EXPECT_EQ(x.dq_raw, y.dq_raw);
    EXPECT_EQ(x.ddq_raw, y.ddq_raw);
    EXPECT_EQ(x.temperature, y.temperature);
  }
  EXPECT_EQ(a.bms.version_h, b.bms.version_h);
  EXPECT_EQ(a.bms.version_l, b.bms.version_l);
  EXPECT_EQ(a.bms.status, b.bms.status);
  EXPECT_EQ(a.bms.soc, b.bms.soc);
  EXPECT_EQ(a.bms.current_ma, b.bms.current_ma);
  EXPECT_EQ(a.bms.cycle, b.bms.cycle);
  EXPECT_EQ(a.bms.bq_ntc, b.bms.bq_ntc);
  EXPECT_EQ(a.bms.mcu_ntc, b.bms.mcu_ntc);
  EXPECT_EQ(a.bms.cell_voltage_mv, b.bms.cell_voltage_mv);
  EXPECT_EQ(a.foot_force, b.foot_force);
  EXPECT_EQ(a.foot_force_est, b.foot_force_est);
  EXPECT_EQ(a.tick, b.tick);
  EXPECT_EQ(a.wireless_remote, b.wireless_remote);
  EXPECT_EQ(a.reserve, b.reserve);
}

}  // namespace quietstep::robot::go1::test
