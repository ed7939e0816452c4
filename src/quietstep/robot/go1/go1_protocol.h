#pragma once
// The Go1 low-level UDP protocol (unitree_legged_sdk 3.8.x), implemented from the facts in
// docs/references.md [go1-sdk]: the *wire* packets (LowCmd 614 bytes, LowState 807 bytes, not
// the SDK's in-memory structs), their fixed-point motor fields, and the CRC over 32-bit words.
// Bytes are written and read one by one, little-endian; no struct punning.
//
// Both directions of both packets are here: the controller encodes LowCmd and decodes
// LowState; the robot emulator (sim/go1_emulator.h) decodes LowCmd and encodes LowState.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace quietstep::robot::go1 {

inline constexpr std::size_t kLowCmdSize = 614;
inline constexpr std::size_t kLowStateSize = 807;
inline constexpr int kMotorSlots = 20;  // only 0..11 are used (docs/references.md [go1-sdk])
inline constexpr std::uint8_t kHead0 = 0xFE, kHead1 = 0xEF;
inline constexpr std::uint8_t kLowLevelFlag = 0xFF;
inline constexpr std::uint8_t kModeServo = 0x0A, kModeDamping = 0x00;

using LowCmdBytes = std::array<std::uint8_t, kLowCmdSize>;
using LowStateBytes = std::array<std::uint8_t, kLowStateSize>;

// Where the CRC is stored: the plain CRC-32/MPEG-2 value, or the obfuscated form
// (XOR 0xEDCAB9DE, bytes rotated to [b1, b2, b3, b0]); docs/references.md [go1-sdk].
enum class CrcForm { kPlain, kObfuscated };

// One motor command slot, in engineering units. On the wire tau, kp, kd are fixed point:
// tau × 256, kp × 32, kd × 16 as int16 (truncated); q, dq float32.
struct MotorCommand {
  std::uint8_t mode = kModeServo;
  float q = 2.146e9f;   // PosStopF: position term off
  float dq = 16000.0f;  // VelStopF: velocity term off
  float tau = 0.0f;     // N m, |tau| < 128
  float kp = 0.0f;      // N m/rad, [0, 1024)
  float kd = 0.0f;      // N m s/rad, [0, 2048)
};

struct LowCmdPacket {
  std::uint8_t level_flag = kLowLevelFlag;
  std::uint8_t frame_reserve = 0;
  std::array<std::uint32_t, 2> sn{};
  std::array<std::uint32_t, 2> version{};
  std::uint16_t bandwidth = 0;
  std::array<MotorCommand, kMotorSlots> motors{};
  std::array<std::uint8_t, 4> bms{};
  std::array<std::uint8_t, 40> wireless_remote{};
  std::uint32_t reserve = 0;
};

struct ImuState {
  std::array<float, 4> quaternion{1.0f, 0.0f, 0.0f, 0.0f};  // w, x, y, z (body -> world)
  std::array<float, 3> gyroscope{};      // rad/s, body frame
  std::array<float, 3> accelerometer{};  // m/s^2, body frame
  std::array<float, 3> rpy{};            // rad
  std::int8_t temperature = 0;           // °C
};

// One motor state slot. On the wire ddq and ddq_raw are int16 (unscaled), tau_est int16 × 1/256.
struct MotorState {
  std::uint8_t mode = kModeDamping;
  float q = 0.0f, dq = 0.0f, ddq = 0.0f, tau_est = 0.0f;
  float q_raw = 0.0f, dq_raw = 0.0f, ddq_raw = 0.0f;
  std::int8_t temperature = 0;
};

struct BmsState {
  std::uint8_t version_h = 0, version_l = 0, status = 0, soc = 0;  // soc in %
  std::int32_t current_ma = 0;
  std::uint16_t cycle = 0;
  std::array<std::int8_t, 2> bq_ntc{}, mcu_ntc{};
  std::array<std::uint16_t, 10> cell_voltage_mv{};  // on the wire one byte each, × 32 mV
};

struct LowStatePacket {
  std::uint8_t level_flag = kLowLevelFlag;
  std::uint8_t frame_reserve = 0;
  std::array<std::uint32_t, 2> sn{};
  std::array<std::uint32_t, 2> version{};
  std::uint16_t bandwidth = 0;
  ImuState imu;
  std::array<MotorState, kMotorSlots> motors{};
  BmsState bms;
  std::array<std::int16_t, 4> foot_force{};      // raw foot sensor, leg order FR, FL, RR, RL
  std::array<std::int16_t, 4> foot_force_est{};
  std::uint32_t tick = 0;                        // robot clock, ms
  std::array<std::uint8_t, 40> wireless_remote{};
  std::uint32_t reserve = 0;
};

// Why a packet was refused. Encoders refuse values the wire cannot carry (rather than
// wrapping a torque of 200 N m into a negative int16).
enum class PacketError {
  kNone,
  kWrongSize,      // datagram length is not the packet's
  kBadHead,        // first two bytes are not FE EF
  kBadLevelFlag,   // not the low-level flag 0xFF
  kBadCrc,         // CRC does not match in the accepted form(s)
  kNonFinite,      // a float field is NaN or infinite
  kOutOfRange,     // a field outside what the wire can carry / physically possible
};
std::string_view toString(PacketError error);

// Counts of accepted and refused packets, by reason.
struct PacketStats {
  std::uint64_t accepted = 0;
  std::array<std::uint64_t, 7> refused{};  // indexed by PacketError (kNone unused)
  void count(PacketError e);
  std::uint64_t refusedTotal() const;
};
// The refusals by reason, "bad CRC 3, wrong size 1", or "none".
std::string refusedText(const PacketStats& stats);

// CRC-32/MPEG-2 over `num_words` little-endian 32-bit words of `data` (docs/references.md [go1-sdk]).
std::uint32_t crc32Words(const std::uint8_t* data, std::size_t num_words);

// Which CRC forms a decoder accepts.
enum class CrcAccept { kPlain, kObfuscated, kEither };

// What the codec checks, in this order (the first failure is returned):
//   decoders: size (kWrongSize), head FE EF (kBadHead), level flag 0xFF (kBadLevelFlag), CRC over the
//   first size/4 - 1 words in the accepted form(s) (kBadCrc), then the values below.
//   Encoders check the same values (a level flag other than 0xFF is kBadLevelFlag), so whatever one
//   side encodes the other decodes; on refusal `out` is untouched.
// Values, LowCmd, all 20 slots: q, dq, tau, kp, kd finite (kNonFinite; PosStopF / VelStopF are finite);
//   mode servo or damping, |tau| < 128, kp in [0, 1024), kd in [0, 2048) (kOutOfRange).
// Values, LowState: every float (IMU, all 20 motor slots) finite (kNonFinite); then (kOutOfRange)
//   | |quaternion| - 1 | <= kQuaternionNormTolerance, |gyroscope| <= kMaxAbsGyro, |accelerometer| <=
//   kMaxAbsAccel, |rpy| <= kMaxAbsRpy (each component); on motors 0..11 |q| <= kMaxAbsJointAngle and
//   |dq| <= kMaxAbsJointSpeed; on all slots tau_est, ddq, ddq_raw must fit their int16 (|tau_est| < 128)
//   and cell voltages their byte (mv / 32 <= 255). The bounds are what no Go1 can report, far outside
//   its sensors' ranges: plausibility (joint limits, the IMU's range) is SensorCheck's job. Fields the
//   controller does not act on (modes, temperatures, BMS, foot force, raw values) are not range-checked,
//   so a quirk there cannot starve the controller of state. A non-finite value anywhere is reported
//   before an out-of-range one. The motor slots' reserve bytes are written as zero and not read.
inline constexpr double kQuaternionNormTolerance = 0.1;
inline constexpr float kMaxAbsGyro = 100.0f;        // rad/s, ~3x the IMU's +-2000 deg/s range
inline constexpr float kMaxAbsAccel = 500.0f;       // m/s^2, ~3x the IMU's +-16 g range
inline constexpr float kMaxAbsRpy = 3.1516f;        // rad, pi + 0.01
inline constexpr float kMaxAbsJointAngle = 10.0f;   // rad; every joint's travel lies within +-4.6 rad
inline constexpr float kMaxAbsJointSpeed = 200.0f;  // rad/s, ~7x the fastest motor's no-load speed

// Controller side. encodeLowCmd fills `out` (CRC included) or returns why it cannot.
PacketError encodeLowCmd(const LowCmdPacket& packet, CrcForm crc, LowCmdBytes& out);
// Decodes one datagram of `size` bytes; `out` is written only on kNone.
PacketError decodeLowState(const std::uint8_t* data, std::size_t size, CrcAccept crc, LowStatePacket& out);

// Robot side (the emulator, and tests).
PacketError encodeLowState(const LowStatePacket& packet, CrcForm crc, LowStateBytes& out);
PacketError decodeLowCmd(const std::uint8_t* data, std::size_t size, CrcAccept crc, LowCmdPacket& out);

}  // namespace quietstep::robot::go1
