#include "quietstep/robot/go1/go1_protocol.h"

#include <cmath>
#include <cstring>

#include "quietstep/common/types.h"

namespace quietstep::robot::go1 {
namespace {

// ---------------------------------------------------------------------------------------------
// Wire layout (docs/references.md [go1-sdk]). Offsets are bytes from the start of the datagram, or from the start
// of one motor slot for the per-slot constants (kCmdMode.., kStMode..).

// Header shared by both packets.
constexpr std::size_t kHeadAt = 0, kLevelFlagAt = 2, kFrameReserveAt = 3, kSnAt = 4, kVersionAt = 12, kBandwidthAt = 20;

// LowCmd: 20 motor slots of 27 bytes from offset 22.
constexpr std::size_t kCmdMotorsAt = 22, kCmdMotorStride = 27;
constexpr std::size_t kCmdMode = 0, kCmdQ = 1, kCmdDq = 5, kCmdTau = 9, kCmdKp = 11, kCmdKd = 13, kCmdReserve = 15;
constexpr std::size_t kCmdBmsAt = 562, kCmdRemoteAt = 566, kCmdReserveAt = 606, kCmdCrcAt = 610;

// LowState: IMU at 22, 20 motor slots of 32 bytes from offset 75.
constexpr std::size_t kImuQuatAt = 22, kImuGyroAt = 38, kImuAccelAt = 50, kImuRpyAt = 62, kImuTempAt = 74;
constexpr std::size_t kStateMotorsAt = 75, kStateMotorStride = 32;
constexpr std::size_t kStMode = 0, kStQ = 1, kStDq = 5, kStDdq = 9, kStTauEst = 11, kStQRaw = 13, kStDqRaw = 17,
                      kStDdqRaw = 21, kStTemp = 23, kStReserve = 24;
constexpr std::size_t kBmsVersionHAt = 715, kBmsVersionLAt = 716, kBmsStatusAt = 717, kBmsSocAt = 718,
                      kBmsCurrentAt = 719, kBmsCycleAt = 723, kBmsBqNtcAt = 725, kBmsMcuNtcAt = 727, kBmsCellAt = 729;
constexpr std::size_t kFootForceAt = 739, kFootForceEstAt = 747, kTickAt = 755, kStateRemoteAt = 759,
                      kStateReserveAt = 799, kStateCrcAt = 803;

// Fixed-point scales of the motor fields (value on the wire = trunc(value * scale)).
constexpr float kTauScale = 256.0f, kKpScale = 32.0f, kKdScale = 16.0f;
constexpr float kMaxAbsTau = 128.0f, kMaxKp = 1024.0f, kMaxKd = 2048.0f;
constexpr unsigned kCellVoltageStepMv = 32;

constexpr std::uint32_t kCrcPolynomial = 0x04C11DB7u;
constexpr std::uint32_t kCrcObfuscationXor = 0xEDCAB9DEu;

// ---------------------------------------------------------------------------------------------
// Little-endian byte access. The buffer is never cast to a struct: alignment and padding of the
// host do not matter, and the code reads like the offset tables.

void putU8(std::uint8_t* p, std::uint8_t v) { p[0] = v; }
void putU16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void putU32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void putI8(std::uint8_t* p, std::int8_t v) { p[0] = static_cast<std::uint8_t>(v); }
void putI16(std::uint8_t* p, std::int16_t v) { putU16(p, static_cast<std::uint16_t>(v)); }
void putI32(std::uint8_t* p, std::int32_t v) { putU32(p, static_cast<std::uint32_t>(v)); }
void putF32(std::uint8_t* p, float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  putU32(p, bits);
}

std::uint16_t getU16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t getU32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
std::int8_t getI8(const std::uint8_t* p) { return static_cast<std::int8_t>(p[0]); }
std::int16_t getI16(const std::uint8_t* p) { return static_cast<std::int16_t>(getU16(p)); }
std::int32_t getI32(const std::uint8_t* p) { return static_cast<std::int32_t>(getU32(p)); }
float getF32(const std::uint8_t* p) {
  const std::uint32_t bits = getU32(p);
  float v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

// trunc(value * scale) as int16; the caller has checked that it fits.
std::int16_t toFixed(float value, float scale) { return static_cast<std::int16_t>(std::trunc(value * scale)); }
float fromFixed(std::int16_t raw, float scale) { return static_cast<float>(raw) / scale; }

// ---------------------------------------------------------------------------------------------
// CRC

// Table for the MSB-first CRC, one input byte at a time.
struct CrcTable {
  std::uint32_t entry[256];
  constexpr CrcTable() : entry() {
    for (std::uint32_t byte = 0; byte < 256; ++byte) {
      std::uint32_t crc = byte << 24;
      for (int bit = 0; bit < 8; ++bit) crc = (crc & 0x80000000u) ? (crc << 1) ^ kCrcPolynomial : crc << 1;
      entry[byte] = crc;
    }
  }
};
constexpr CrcTable kCrcTable;

// The obfuscated form as a 32-bit value stored little-endian: rotating right by 8 bits puts the
// little-endian bytes [b0, b1, b2, b3] of (crc ^ magic) in the order [b1, b2, b3, b0].
std::uint32_t obfuscate(std::uint32_t crc) {
  const std::uint32_t x = crc ^ kCrcObfuscationXor;
  return (x >> 8) | (x << 24);
}

void storeCrc(std::uint8_t* packet, std::size_t size, std::size_t crc_at, CrcForm form) {
  const std::uint32_t crc = crc32Words(packet, size / 4 - 1);
  putU32(packet + crc_at, form == CrcForm::kObfuscated ? obfuscate(crc) : crc);
}

bool crcMatches(const std::uint8_t* packet, std::size_t size, std::size_t crc_at, CrcAccept accept) {
  const std::uint32_t crc = crc32Words(packet, size / 4 - 1);
  const std::uint32_t stored = getU32(packet + crc_at);
  const bool plain = stored == crc, obfuscated = stored == obfuscate(crc);
  switch (accept) {
    case CrcAccept::kPlain:
      return plain;
    case CrcAccept::kObfuscated:
      return obfuscated;
    case CrcAccept::kEither:
      return plain || obfuscated;
  }
  return false;
}

// Size, head, level flag, CRC: the checks that come before any field is read.
PacketError checkFraming(const std::uint8_t* data, std::size_t size, std::size_t expected_size, std::size_t crc_at,
                         CrcAccept accept) {
  if (data == nullptr || size != expected_size) return PacketError::kWrongSize;
  if (data[kHeadAt] != kHead0 || data[kHeadAt + 1] != kHead1) return PacketError::kBadHead;
  if (data[kLevelFlagAt] != kLowLevelFlag) return PacketError::kBadLevelFlag;
  if (!crcMatches(data, size, crc_at, accept)) return PacketError::kBadCrc;
  return PacketError::kNone;
}

// ---------------------------------------------------------------------------------------------
// Header (bytes 0..21), identical in both packets.

template <typename Packet>
void writeHeader(const Packet& p, std::uint8_t* out) {
  putU8(out + kHeadAt, kHead0);
  putU8(out + kHeadAt + 1, kHead1);
  putU8(out + kLevelFlagAt, p.level_flag);
  putU8(out + kFrameReserveAt, p.frame_reserve);
  for (int i = 0; i < 2; ++i) {
    putU32(out + kSnAt + 4 * i, p.sn[i]);
    putU32(out + kVersionAt + 4 * i, p.version[i]);
  }
  putU16(out + kBandwidthAt, p.bandwidth);
}

template <typename Packet>
void readHeader(const std::uint8_t* in, Packet& p) {
  p.level_flag = in[kLevelFlagAt];
  p.frame_reserve = in[kFrameReserveAt];
  for (int i = 0; i < 2; ++i) {
    p.sn[i] = getU32(in + kSnAt + 4 * i);
    p.version[i] = getU32(in + kVersionAt + 4 * i);
  }
  p.bandwidth = getU16(in + kBandwidthAt);
}

template <std::size_t N>
void writeBytes(const std::array<std::uint8_t, N>& bytes, std::uint8_t* out) {
  std::memcpy(out, bytes.data(), N);
}
template <std::size_t N>
void readBytes(const std::uint8_t* in, std::array<std::uint8_t, N>& bytes) {
  std::memcpy(bytes.data(), in, N);
}

// ---------------------------------------------------------------------------------------------
// LowCmd validation: the same rules for the encoder (what the wire can carry) and the decoder
// (what a command may say), so every encoded command decodes and vice versa.

PacketError checkLowCmd(const LowCmdPacket& p) {
  if (p.level_flag != kLowLevelFlag) return PacketError::kBadLevelFlag;
  for (const MotorCommand& m : p.motors) {
    // The stop sentinels (PosStopF, VelStopF) are ordinary finite floats on the wire.
    if (!std::isfinite(m.q) || !std::isfinite(m.dq) || !std::isfinite(m.tau) || !std::isfinite(m.kp) ||
        !std::isfinite(m.kd))
      return PacketError::kNonFinite;
  }
  for (const MotorCommand& m : p.motors) {
    if (m.mode != kModeServo && m.mode != kModeDamping) return PacketError::kOutOfRange;
    if (!(std::fabs(m.tau) < kMaxAbsTau)) return PacketError::kOutOfRange;
    if (!(m.kp >= 0.0f && m.kp < kMaxKp)) return PacketError::kOutOfRange;
    if (!(m.kd >= 0.0f && m.kd < kMaxKd)) return PacketError::kOutOfRange;
  }
  return PacketError::kNone;
}

void writeMotorCommand(const MotorCommand& m, std::uint8_t* slot) {
  putU8(slot + kCmdMode, m.mode);
  putF32(slot + kCmdQ, m.q);
  putF32(slot + kCmdDq, m.dq);
  putI16(slot + kCmdTau, toFixed(m.tau, kTauScale));
  putI16(slot + kCmdKp, toFixed(m.kp, kKpScale));
  putI16(slot + kCmdKd, toFixed(m.kd, kKdScale));
  std::memset(slot + kCmdReserve, 0, kCmdMotorStride - kCmdReserve);
}

MotorCommand readMotorCommand(const std::uint8_t* slot) {
  MotorCommand m;
  m.mode = slot[kCmdMode];
  m.q = getF32(slot + kCmdQ);
  m.dq = getF32(slot + kCmdDq);
  m.tau = fromFixed(getI16(slot + kCmdTau), kTauScale);
  m.kp = fromFixed(getI16(slot + kCmdKp), kKpScale);
  m.kd = fromFixed(getI16(slot + kCmdKd), kKdScale);
  return m;
}

// ---------------------------------------------------------------------------------------------
// LowState validation, shared by encoder and decoder (see the header for the list).

bool allFinite(const float* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

bool allWithin(const float* v, int n, float bound) {
  for (int i = 0; i < n; ++i)
    if (!(std::fabs(v[i]) <= bound)) return false;
  return true;
}

// Does trunc(value * scale) fit an int16?
bool fitsInt16(float value, float scale) {
  const double scaled = std::trunc(static_cast<double>(value) * scale);
  return scaled >= -32768.0 && scaled <= 32767.0;
}

PacketError checkImu(const ImuState& imu) {
  if (!allFinite(imu.quaternion.data(), 4) || !allFinite(imu.gyroscope.data(), 3) ||
      !allFinite(imu.accelerometer.data(), 3) || !allFinite(imu.rpy.data(), 3))
    return PacketError::kNonFinite;
  const std::array<float, 4>& q = imu.quaternion;
  const double norm = std::sqrt(static_cast<double>(q[0]) * q[0] + static_cast<double>(q[1]) * q[1] +
                                static_cast<double>(q[2]) * q[2] + static_cast<double>(q[3]) * q[3]);
  if (!(std::fabs(norm - 1.0) <= kQuaternionNormTolerance)) return PacketError::kOutOfRange;
  if (!allWithin(imu.gyroscope.data(), 3, kMaxAbsGyro) || !allWithin(imu.accelerometer.data(), 3, kMaxAbsAccel) ||
      !allWithin(imu.rpy.data(), 3, kMaxAbsRpy))
    return PacketError::kOutOfRange;
  return PacketError::kNone;
}

PacketError checkMotorStates(const std::array<MotorState, kMotorSlots>& motors) {
  for (const MotorState& m : motors) {
    const float floats[] = {m.q, m.dq, m.ddq, m.tau_est, m.q_raw, m.dq_raw, m.ddq_raw};
    if (!allFinite(floats, 7)) return PacketError::kNonFinite;
  }
  for (int i = 0; i < kMotorSlots; ++i) {
    const MotorState& m = motors[i];
    // What the int16 fields can carry (the decoder produces only such values).
    if (!(std::fabs(m.tau_est) < kMaxAbsTau) || !fitsInt16(m.ddq, 1.0f) || !fitsInt16(m.ddq_raw, 1.0f))
      return PacketError::kOutOfRange;
    // Physical bounds only on the 12 joints that exist (slots 0..11, the joint order).
    if (i < kNumJoints && (!(std::fabs(m.q) <= kMaxAbsJointAngle) || !(std::fabs(m.dq) <= kMaxAbsJointSpeed)))
      return PacketError::kOutOfRange;
  }
  return PacketError::kNone;
}

PacketError checkLowState(const LowStatePacket& p) {
  if (p.level_flag != kLowLevelFlag) return PacketError::kBadLevelFlag;
  const PacketError imu = checkImu(p.imu);
  const PacketError motors = checkMotorStates(p.motors);
  // Non-finite anywhere takes precedence over out of range anywhere.
  if (imu == PacketError::kNonFinite || motors == PacketError::kNonFinite) return PacketError::kNonFinite;
  if (imu != PacketError::kNone) return imu;
  if (motors != PacketError::kNone) return motors;
  for (std::uint16_t mv : p.bms.cell_voltage_mv)
    if (mv / kCellVoltageStepMv > 0xFF) return PacketError::kOutOfRange;
  return PacketError::kNone;
}

void writeMotorState(const MotorState& m, std::uint8_t* slot) {
  putU8(slot + kStMode, m.mode);
  putF32(slot + kStQ, m.q);
  putF32(slot + kStDq, m.dq);
  putI16(slot + kStDdq, toFixed(m.ddq, 1.0f));
  putI16(slot + kStTauEst, toFixed(m.tau_est, kTauScale));
  putF32(slot + kStQRaw, m.q_raw);
  putF32(slot + kStDqRaw, m.dq_raw);
  putI16(slot + kStDdqRaw, toFixed(m.ddq_raw, 1.0f));
  putI8(slot + kStTemp, m.temperature);
  std::memset(slot + kStReserve, 0, kStateMotorStride - kStReserve);
}

MotorState readMotorState(const std::uint8_t* slot) {
  MotorState m;
  m.mode = slot[kStMode];
  m.q = getF32(slot + kStQ);
  m.dq = getF32(slot + kStDq);
  m.ddq = static_cast<float>(getI16(slot + kStDdq));
  m.tau_est = fromFixed(getI16(slot + kStTauEst), kTauScale);
  m.q_raw = getF32(slot + kStQRaw);
  m.dq_raw = getF32(slot + kStDqRaw);
  m.ddq_raw = static_cast<float>(getI16(slot + kStDdqRaw));
  m.temperature = getI8(slot + kStTemp);
  return m;
}

void writeImu(const ImuState& imu, std::uint8_t* out) {
  for (int i = 0; i < 4; ++i) putF32(out + kImuQuatAt + 4 * i, imu.quaternion[i]);
  for (int i = 0; i < 3; ++i) {
    putF32(out + kImuGyroAt + 4 * i, imu.gyroscope[i]);
    putF32(out + kImuAccelAt + 4 * i, imu.accelerometer[i]);
    putF32(out + kImuRpyAt + 4 * i, imu.rpy[i]);
  }
  putI8(out + kImuTempAt, imu.temperature);
}

ImuState readImu(const std::uint8_t* in) {
  ImuState imu;
  for (int i = 0; i < 4; ++i) imu.quaternion[i] = getF32(in + kImuQuatAt + 4 * i);
  for (int i = 0; i < 3; ++i) {
    imu.gyroscope[i] = getF32(in + kImuGyroAt + 4 * i);
    imu.accelerometer[i] = getF32(in + kImuAccelAt + 4 * i);
    imu.rpy[i] = getF32(in + kImuRpyAt + 4 * i);
  }
  imu.temperature = getI8(in + kImuTempAt);
  return imu;
}

void writeBms(const BmsState& bms, std::uint8_t* out) {
  putU8(out + kBmsVersionHAt, bms.version_h);
  putU8(out + kBmsVersionLAt, bms.version_l);
  putU8(out + kBmsStatusAt, bms.status);
  putU8(out + kBmsSocAt, bms.soc);
  putI32(out + kBmsCurrentAt, bms.current_ma);
  putU16(out + kBmsCycleAt, bms.cycle);
  for (int i = 0; i < 2; ++i) {
    putI8(out + kBmsBqNtcAt + i, bms.bq_ntc[i]);
    putI8(out + kBmsMcuNtcAt + i, bms.mcu_ntc[i]);
  }
  for (int i = 0; i < 10; ++i)
    putU8(out + kBmsCellAt + i, static_cast<std::uint8_t>(bms.cell_voltage_mv[i] / kCellVoltageStepMv));
}

BmsState readBms(const std::uint8_t* in) {
  BmsState bms;
  bms.version_h = in[kBmsVersionHAt];
  bms.version_l = in[kBmsVersionLAt];
  bms.status = in[kBmsStatusAt];
  bms.soc = in[kBmsSocAt];
  bms.current_ma = getI32(in + kBmsCurrentAt);
  bms.cycle = getU16(in + kBmsCycleAt);
  for (int i = 0; i < 2; ++i) {
    bms.bq_ntc[i] = getI8(in + kBmsBqNtcAt + i);
    bms.mcu_ntc[i] = getI8(in + kBmsMcuNtcAt + i);
  }
  for (int i = 0; i < 10; ++i)
    bms.cell_voltage_mv[i] = static_cast<std::uint16_t>(in[kBmsCellAt + i] * kCellVoltageStepMv);
  return bms;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::string_view toString(PacketError error) {
  switch (error) {
    case PacketError::kNone:
      return "none";
    case PacketError::kWrongSize:
      return "wrong size";
    case PacketError::kBadHead:
      return "bad head (not FE EF)";
    case PacketError::kBadLevelFlag:
      return "bad level flag (not 0xFF)";
    case PacketError::kBadCrc:
      return "bad CRC";
    case PacketError::kNonFinite:
      return "non-finite value";
    case PacketError::kOutOfRange:
      return "value out of range";
  }
  return "unknown packet error";
}

void PacketStats::count(PacketError e) {
  if (e == PacketError::kNone) {
    ++accepted;
    return;
  }
  const auto index = static_cast<std::size_t>(e);
  if (index < refused.size()) ++refused[index];
}

std::uint64_t PacketStats::refusedTotal() const {
  std::uint64_t total = 0;
  for (std::uint64_t n : refused) total += n;
  return total;
}

std::uint32_t crc32Words(const std::uint8_t* data, std::size_t num_words) {
  // Feeding a little-endian word from bit 31 down is feeding its bytes b3, b2, b1, b0 MSB first.
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t w = 0; w < num_words; ++w) {
    const std::uint8_t* word = data + 4 * w;
    for (int b = 3; b >= 0; --b) crc = (crc << 8) ^ kCrcTable.entry[((crc >> 24) ^ word[b]) & 0xFFu];
  }
  return crc;
}

PacketError encodeLowCmd(const LowCmdPacket& packet, CrcForm crc, LowCmdBytes& out) {
  const PacketError error = checkLowCmd(packet);
  if (error != PacketError::kNone) return error;
  std::uint8_t* p = out.data();
  writeHeader(packet, p);
  for (int i = 0; i < kMotorSlots; ++i) writeMotorCommand(packet.motors[i], p + kCmdMotorsAt + kCmdMotorStride * i);
  writeBytes(packet.bms, p + kCmdBmsAt);
  writeBytes(packet.wireless_remote, p + kCmdRemoteAt);
  putU32(p + kCmdReserveAt, packet.reserve);
  storeCrc(p, kLowCmdSize, kCmdCrcAt, crc);
  return PacketError::kNone;
}

PacketError decodeLowCmd(const std::uint8_t* data, std::size_t size, CrcAccept crc, LowCmdPacket& out) {
  const PacketError framing = checkFraming(data, size, kLowCmdSize, kCmdCrcAt, crc);
  if (framing != PacketError::kNone) return framing;
  LowCmdPacket p;
  readHeader(data, p);
  for (int i = 0; i < kMotorSlots; ++i) p.motors[i] = readMotorCommand(data + kCmdMotorsAt + kCmdMotorStride * i);
  readBytes(data + kCmdBmsAt, p.bms);
  readBytes(data + kCmdRemoteAt, p.wireless_remote);
  p.reserve = getU32(data + kCmdReserveAt);
  const PacketError values = checkLowCmd(p);
  if (values != PacketError::kNone) return values;
  out = p;
  return PacketError::kNone;
}

PacketError encodeLowState(const LowStatePacket& packet, CrcForm crc, LowStateBytes& out) {
  const PacketError error = checkLowState(packet);
  if (error != PacketError::kNone) return error;
  std::uint8_t* p = out.data();
  writeHeader(packet, p);
  writeImu(packet.imu, p);
  for (int i = 0; i < kMotorSlots; ++i) writeMotorState(packet.motors[i], p + kStateMotorsAt + kStateMotorStride * i);
  writeBms(packet.bms, p);
  for (int i = 0; i < 4; ++i) {
    putI16(p + kFootForceAt + 2 * i, packet.foot_force[i]);
    putI16(p + kFootForceEstAt + 2 * i, packet.foot_force_est[i]);
  }
  putU32(p + kTickAt, packet.tick);
  writeBytes(packet.wireless_remote, p + kStateRemoteAt);
  putU32(p + kStateReserveAt, packet.reserve);
  storeCrc(p, kLowStateSize, kStateCrcAt, crc);
  return PacketError::kNone;
}

PacketError decodeLowState(const std::uint8_t* data, std::size_t size, CrcAccept crc, LowStatePacket& out) {
  const PacketError framing = checkFraming(data, size, kLowStateSize, kStateCrcAt, crc);
  if (framing != PacketError::kNone) return framing;
  LowStatePacket p;
  readHeader(data, p);
  p.imu = readImu(data);
  for (int i = 0; i < kMotorSlots; ++i) p.motors[i] = readMotorState(data + kStateMotorsAt + kStateMotorStride * i);
  p.bms = readBms(data);
  for (int i = 0; i < 4; ++i) {
    p.foot_force[i] = getI16(data + kFootForceAt + 2 * i);
    p.foot_force_est[i] = getI16(data + kFootForceEstAt + 2 * i);
  }
  p.tick = getU32(data + kTickAt);
  readBytes(data + kStateRemoteAt, p.wireless_remote);
  p.reserve = getU32(data + kStateReserveAt);
  const PacketError values = checkLowState(p);
  if (values != PacketError::kNone) return values;
  out = p;
  return PacketError::kNone;
}

std::string refusedText(const PacketStats& p) {
  std::string text;
  for (int e = 1; e < static_cast<int>(p.refused.size()); ++e) {
    if (p.refused[e] == 0) continue;
    text += (text.empty() ? "" : ", ") + std::string(toString(static_cast<PacketError>(e))) + " " +
            std::to_string(p.refused[e]);
  }
  return text.empty() ? "none" : text;
}

}  // namespace quietstep::robot::go1
