// LowState (807 bytes on the wire, docs/references.md [go1-sdk]): round trips, byte vectors built by hand from the
// documented offsets, and every malformed or physically impossible state rejected with its reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "go1_test_support.h"
#include "quietstep/robot/go1/go1_protocol.h"

namespace quietstep::robot::go1 {
namespace {

using test::sampleLowState;

constexpr std::size_t kCrcAt = 803;
constexpr std::size_t kCovered = 800;  // 200 words

// Offset of field `field` of motor slot `slot` (32-byte slots from 75).
constexpr std::size_t motorAt(int slot, std::size_t field) { return 75 + 32 * static_cast<std::size_t>(slot) + field; }

LowStateBytes encodeOrFail(const LowStatePacket& p, CrcForm form = CrcForm::kPlain) {
  LowStateBytes bytes{};
  EXPECT_EQ(encodeLowState(p, form, bytes), PacketError::kNone);
  return bytes;
}

PacketError decode(const std::uint8_t* data, std::size_t size, CrcAccept accept = CrcAccept::kEither) {
  LowStatePacket out;
  return decodeLowState(data, size, accept, out);
}

TEST(Go1LowState, RoundTripKeepsEveryFieldWithTruncatedFixedPoint) {
  const LowStatePacket in = sampleLowState();
  for (CrcForm form : {CrcForm::kPlain, CrcForm::kObfuscated}) {
    const LowStateBytes bytes = encodeOrFail(in, form);
    LowStatePacket out;
    ASSERT_EQ(decodeLowState(bytes.data(), bytes.size(), CrcAccept::kEither, out), PacketError::kNone);
    LowStatePacket expected = in;
    for (MotorState& m : expected.motors) {
      m.tau_est = test::truncatedFixed(m.tau_est, 256.0);
      m.ddq = test::truncatedFixed(m.ddq, 1.0);
      m.ddq_raw = test::truncatedFixed(m.ddq_raw, 1.0);
    }
    for (std::uint16_t& mv : expected.bms.cell_voltage_mv) mv = static_cast<std::uint16_t>(mv / 32 * 32);
    test::expectSameState(out, expected);
    EXPECT_EQ(out.motors[4].ddq, 12.0f);
    EXPECT_EQ(out.motors[5].ddq_raw, -12.0f);
    EXPECT_EQ(out.bms.cell_voltage_mv[0], 3680);  // 3700 / 32 = 115 -> 115 * 32
    EXPECT_EQ(encodeOrFail(out, form), bytes);
  }
}

struct HandBuilt {
  LowStatePacket packet;
  std::vector<std::uint8_t> bytes;
};

// A state written down from the offset tables: every byte not listed is zero.
HandBuilt handBuiltState() {
  HandBuilt h;
  LowStatePacket& p = h.packet;
  std::vector<std::uint8_t>& b = h.bytes;
  b.assign(kLowStateSize, 0);
  b[0] = 0xFE, b[1] = 0xEF, b[2] = 0xFF;
  p.imu.quaternion = {0.5f, 0.5f, 0.5f, 0.5f};  // 0x3F000000 @22, 26, 30, 34
  for (std::size_t at : {22u, 26u, 30u, 34u}) b[at + 3] = 0x3F;
  p.imu.gyroscope[0] = 0.25f;  // 0x3E800000 @38
  b[40] = 0x80, b[41] = 0x3E;
  p.imu.accelerometer[2] = 9.75f;  // 0x411C0000 @50+8
  b[60] = 0x1C, b[61] = 0x41;
  p.imu.rpy[2] = -0.5f;  // 0xBF000000 @62+8
  b[73] = 0xBF;
  p.imu.temperature = -5;  // @74
  b[74] = 0xFB;
  p.motors[2].mode = kModeServo;  // @75+64
  b[139] = 0x0A;
  p.motors[2].q = -1.25f;  // 0xBFA00000 @140
  b[142] = 0xA0, b[143] = 0xBF;
  p.motors[2].tau_est = 3.0f;  // 768 = 0x0300 @75+64+11 = 150
  b[150] = 0x00, b[151] = 0x03;
  p.motors[7].ddq = -2.0f;  // 0xFFFE @75+224+9 = 308
  b[308] = 0xFE, b[309] = 0xFF;
  p.motors[7].dq_raw = 1.0f;  // 0x3F800000 @75+224+17 = 316
  b[318] = 0x80, b[319] = 0x3F;
  p.motors[7].temperature = 45;  // @75+224+23 = 322
  b[322] = 45;
  p.motors[11].ddq_raw = 16.0f;  // @75+352+21 = 448
  b[448] = 0x10;
  p.motors[19].q_raw = 2.0f;  // 0x40000000 @75+608+13 = 696 (the last slot)
  b[699] = 0x40;
  p.bms.soc = 87;  // @718
  b[718] = 87;
  p.bms.current_ma = -1500;  // 0xFFFFFA24 @719
  b[719] = 0x24, b[720] = 0xFA, b[721] = 0xFF, b[722] = 0xFF;
  p.bms.cycle = 300;  // 0x012C @723
  b[723] = 0x2C, b[724] = 0x01;
  p.bms.bq_ntc[1] = -3;  // @726
  b[726] = 0xFD;
  p.bms.mcu_ntc[0] = 40;  // @727
  b[727] = 40;
  p.bms.cell_voltage_mv[0] = 3712;  // 116 x 32 @729
  b[729] = 116;
  p.bms.cell_voltage_mv[9] = 8160;  // 255 x 32 @738
  b[738] = 0xFF;
  p.foot_force[3] = 0x1234;  // RL @739+6
  b[745] = 0x34, b[746] = 0x12;
  p.foot_force_est[0] = -1;  // @747
  b[747] = 0xFF, b[748] = 0xFF;
  p.tick = 0x01020304u;  // @755
  b[755] = 0x04, b[756] = 0x03, b[757] = 0x02, b[758] = 0x01;
  p.wireless_remote[0] = 0x42;  // @759
  b[759] = 0x42;
  p.reserve = 0x0000ABCDu;  // @799
  b[799] = 0xCD, b[800] = 0xAB;
  return h;
}

TEST(Go1LowState, DecodesTheHandBuiltBytes) {
  HandBuilt h = handBuiltState();
  test::sealPlain(h.bytes.data(), kLowStateSize, kCrcAt);
  LowStatePacket out;
  ASSERT_EQ(decodeLowState(h.bytes.data(), h.bytes.size(), CrcAccept::kPlain, out), PacketError::kNone);
  test::expectSameState(out, h.packet);
}

TEST(Go1LowState, EncodesTheHandBuiltBytesInBothCrcForms) {
  HandBuilt h = handBuiltState();
  std::vector<std::uint8_t> plain = h.bytes, obfuscated = h.bytes;
  test::sealPlain(plain.data(), kLowStateSize, kCrcAt);
  test::sealObfuscated(obfuscated.data(), kLowStateSize, kCrcAt);
  const LowStateBytes p = encodeOrFail(h.packet, CrcForm::kPlain);
  const LowStateBytes o = encodeOrFail(h.packet, CrcForm::kObfuscated);
  EXPECT_EQ(std::vector<std::uint8_t>(p.begin(), p.end()), plain);
  EXPECT_EQ(std::vector<std::uint8_t>(o.begin(), o.end()), obfuscated);
  // The CRC covers bytes 0..799 and sits at 803, little-endian.
  const std::uint32_t crc = test::referenceCrcWords(plain.data(), 200);
  EXPECT_EQ(p[803] | (p[804] << 8) | (p[805] << 16) | (static_cast<std::uint32_t>(p[806]) << 24), crc);
  EXPECT_EQ(decode(o.data(), o.size(), CrcAccept::kPlain), PacketError::kBadCrc);
  EXPECT_EQ(decode(o.data(), o.size(), CrcAccept::kObfuscated), PacketError::kNone);
  EXPECT_EQ(decode(p.data(), p.size(), CrcAccept::kObfuscated), PacketError::kBadCrc);
}

TEST(Go1LowState, MalformedDatagramsAreRejectedWithTheirReasonAndCounted) {
  const LowStateBytes good = encodeOrFail(sampleLowState());
  const std::vector<std::uint8_t> base(good.begin(), good.end());
  PacketStats stats;
  auto check = [&](std::vector<std::uint8_t> bytes, PacketError expected, const char* what) {
    LowStatePacket out;
    out.tick = 42;
    const PacketError e = decodeLowState(bytes.data(), bytes.size(), CrcAccept::kEither, out);
    EXPECT_EQ(e, expected) << what << ": got " << toString(e);
    if (e != PacketError::kNone) {
      EXPECT_EQ(out.tick, 42u) << what << ": output written on refusal";
    }
    stats.count(e);
  };
  check(base, PacketError::kNone, "the good packet");
  check({}, PacketError::kWrongSize, "empty");
  check(std::vector<std::uint8_t>(base.begin(), base.end() - 1), PacketError::kWrongSize, "one byte short");
  std::vector<std::uint8_t> longer = base;
  longer.push_back(0);
  check(longer, PacketError::kWrongSize, "one byte long");
  check(std::vector<std::uint8_t>(kLowCmdSize, 0), PacketError::kWrongSize, "a LowCmd-sized datagram");
  std::vector<std::uint8_t> head = base;
  head[0] = 0xFF;
  check(head, PacketError::kBadHead, "bad head");
  std::vector<std::uint8_t> flag = base;
  flag[2] = 0xEE;
  test::sealPlain(flag.data(), kLowStateSize, kCrcAt);
  check(flag, PacketError::kBadLevelFlag, "high-level flag, valid CRC");
  std::vector<std::uint8_t> crc = base;
  crc[kCrcAt + 2] ^= 0x10;
  check(crc, PacketError::kBadCrc, "bad CRC");

  EXPECT_EQ(stats.accepted, 1u);
  EXPECT_EQ(stats.refused[static_cast<int>(PacketError::kWrongSize)], 4u);
  EXPECT_EQ(stats.refused[static_cast<int>(PacketError::kBadHead)], 1u);
  EXPECT_EQ(stats.refused[static_cast<int>(PacketError::kBadLevelFlag)], 1u);
  EXPECT_EQ(stats.refused[static_cast<int>(PacketError::kBadCrc)], 1u);
  EXPECT_EQ(stats.refusedTotal(), 7u);
  LowStatePacket unused;
  EXPECT_EQ(decodeLowState(nullptr, 0, CrcAccept::kEither, unused), PacketError::kWrongSize);
}

TEST(Go1LowState, EveryBitFlipInTheCoveredBytesOrTheCrcIsRejected) {
  const LowStateBytes good = encodeOrFail(sampleLowState(), CrcForm::kPlain);
  PacketStats stats;
  for (std::size_t byte = 0; byte < kLowStateSize; ++byte) {
    if (byte >= kCovered && byte < kCrcAt) continue;  // reserve bytes 800..802 are not covered
    for (int bit = 0; bit < 8; ++bit) {
      LowStateBytes bad = good;
      bad[byte] ^= static_cast<std::uint8_t>(1u << bit);
      const PacketError e = decode(bad.data(), bad.size());
      const PacketError expected = byte < 2    ? PacketError::kBadHead
                                   : byte == 2 ? PacketError::kBadLevelFlag
                                               : PacketError::kBadCrc;
      ASSERT_EQ(e, expected) << "byte " << byte << " bit " << bit;
      stats.count(e);
    }
  }
  EXPECT_EQ(stats.accepted, 0u);
  EXPECT_EQ(stats.refused[static_cast<int>(PacketError::kBadCrc)], 8u * (800 - 3 + 4));
}

TEST(Go1LowState, TheLastThreeReserveBytesAreNotCovered) {
  LowStateBytes bytes = encodeOrFail(sampleLowState());
  bytes[800] ^= 0x01;
  LowStatePacket out;
  ASSERT_EQ(decodeLowState(bytes.data(), bytes.size(), CrcAccept::kPlain, out), PacketError::kNone);
  EXPECT_EQ(out.reserve, sampleLowState().reserve ^ 0x00000100u);
}

// Edits the good packet's bytes, reseals the CRC, and expects `expected`.
void expectEdit(const std::function<void(std::uint8_t*)>& edit, PacketError expected, const char* what) {
  LowStateBytes bytes = encodeOrFail(sampleLowState());
  edit(bytes.data());
  test::sealObfuscated(bytes.data(), kLowStateSize, kCrcAt);
  LowStatePacket out;
  out.tick = 42;
  const PacketError e = decodeLowState(bytes.data(), bytes.size(), CrcAccept::kObfuscated, out);
  EXPECT_EQ(e, expected) << what << ": got " << toString(e);
  if (e != PacketError::kNone) {
    EXPECT_EQ(out.tick, 42u) << what;
  }
}

void setQuaternion(std::uint8_t* b, float w, float x, float y, float z) {
  test::setF32(b, 22, w);
  test::setF32(b, 26, x);
  test::setF32(b, 30, y);
  test::setF32(b, 34, z);
}

TEST(Go1LowState, NonFiniteFloatsAreRejected) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  expectEdit([&](std::uint8_t* b) { test::setF32(b, 26, nan); }, PacketError::kNonFinite, "NaN quaternion x");
  expectEdit([&](std::uint8_t* b) { test::setF32(b, 42, inf); }, PacketError::kNonFinite, "inf gyroscope y");
  expectEdit([&](std::uint8_t* b) { test::setF32(b, 58, -inf); }, PacketError::kNonFinite, "-inf accelerometer z");
  expectEdit([&](std::uint8_t* b) { test::setF32(b, 66, nan); }, PacketError::kNonFinite, "NaN pitch");
  expectEdit([&](std::uint8_t* b) { test::setF32(b, motorAt(5, 1), nan); }, PacketError::kNonFinite, "NaN q");
  expectEdit([&](std::uint8_t* b) { test::setF32(b, motorAt(11, 5), inf); }, PacketError::kNonFinite, "inf dq");
  expectEdit([&](std::uint8_t* b) { test::setF32(b, motorAt(0, 13), nan); }, PacketError::kNonFinite, "NaN q_raw");
  expectEdit([&](std::uint8_t* b) { test::setF32(b, motorAt(19, 17), nan); }, PacketError::kNonFinite,
             "NaN dq_raw in an unused slot");
  // Non-finite takes precedence over out of range.
  expectEdit(
      [&](std::uint8_t* b) {
        setQuaternion(b, 0, 0, 0, 0);
        test::setF32(b, motorAt(3, 5), nan);
      },
      PacketError::kNonFinite, "zero quaternion and NaN dq");
}

TEST(Go1LowState, PhysicallyImpossibleValuesAreRejected) {
  expectEdit([](std::uint8_t* b) { setQuaternion(b, 0, 0, 0, 0); }, PacketError::kOutOfRange, "zero quaternion");
  expectEdit([](std::uint8_t* b) { setQuaternion(b, 1.11f, 0, 0, 0); }, PacketError::kOutOfRange, "norm 1.11");
  expectEdit([](std::uint8_t* b) { setQuaternion(b, 0, 0, 0, -0.89f); }, PacketError::kOutOfRange, "norm 0.89");
  expectEdit([](std::uint8_t* b) { setQuaternion(b, 0, 1.09f, 0, 0); }, PacketError::kNone, "norm 1.09");
  expectEdit([](std::uint8_t* b) { setQuaternion(b, 0.6f * 0.91f, 0, 0.8f * 0.91f, 0); }, PacketError::kNone,
             "norm 0.91");
  expectEdit([](std::uint8_t* b) { test::setF32(b, 38, -150.0f); }, PacketError::kOutOfRange, "gyroscope 150 rad/s");
  expectEdit([](std::uint8_t* b) { test::setF32(b, 54, 600.0f); }, PacketError::kOutOfRange, "accelerometer 600");
  expectEdit([](std::uint8_t* b) { test::setF32(b, 62, 4.0f); }, PacketError::kOutOfRange, "roll 4 rad");
  expectEdit([](std::uint8_t* b) { test::setF32(b, motorAt(4, 1), 20.0f); }, PacketError::kOutOfRange,
             "joint 4 at 20 rad");
  expectEdit([](std::uint8_t* b) { test::setF32(b, motorAt(0, 5), -300.0f); }, PacketError::kOutOfRange,
             "joint 0 at -300 rad/s");
  expectEdit([](std::uint8_t* b) { test::setU16(b, motorAt(8, 11), 0x8000); }, PacketError::kOutOfRange,
             "tau_est -128 (|tau_est| < 128 both ways)");
  // Unused slots (12..19) and fields the controller does not use are not range-checked.
  expectEdit([](std::uint8_t* b) { test::setF32(b, motorAt(15, 1), 20.0f); }, PacketError::kNone,
             "unused slot at 20 rad");
  expectEdit([](std::uint8_t* b) { test::setF32(b, motorAt(3, 13), 1e6f); }, PacketError::kNone, "q_raw 1e6");
  expectEdit([](std::uint8_t* b) { b[718] = 250; }, PacketError::kNone, "SOC byte 250");
}

TEST(Go1LowState, EncoderRefusesWhatTheWireCannotCarryAndLeavesTheOutputUntouched) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  struct Case {
    const char* what;
    std::function<void(LowStatePacket&)> edit;
    PacketError expected;
  };
  const std::vector<Case> cases = {
      {"zero quaternion",
       [](LowStatePacket& p) {
         p.imu.quaternion = {0, 0, 0, 0};
       },
       PacketError::kOutOfRange},
      {"NaN gyroscope", [&](LowStatePacket& p) { p.imu.gyroscope[1] = nan; }, PacketError::kNonFinite},
      {"NaN ddq", [&](LowStatePacket& p) { p.motors[17].ddq = nan; }, PacketError::kNonFinite},
      {"tau_est 128", [](LowStatePacket& p) { p.motors[2].tau_est = 128.0f; }, PacketError::kOutOfRange},
      {"ddq 40000", [](LowStatePacket& p) { p.motors[3].ddq = 40000.0f; }, PacketError::kOutOfRange},
      {"ddq_raw -40000", [](LowStatePacket& p) { p.motors[3].ddq_raw = -40000.0f; }, PacketError::kOutOfRange},
      {"cell 8192 mV", [](LowStatePacket& p) { p.bms.cell_voltage_mv[4] = 8192; }, PacketError::kOutOfRange},
      {"joint 3 at 11 rad", [](LowStatePacket& p) { p.motors[3].q = 11.0f; }, PacketError::kOutOfRange},
      {"high-level flag", [](LowStatePacket& p) { p.level_flag = 0xEE; }, PacketError::kBadLevelFlag},
  };
  for (const Case& c : cases) {
    LowStatePacket p = sampleLowState();
    c.edit(p);
    LowStateBytes out;
    out.fill(0xAB);
    EXPECT_EQ(encodeLowState(p, CrcForm::kPlain, out), c.expected) << c.what;
    EXPECT_TRUE(std::all_of(out.begin(), out.end(), [](std::uint8_t b) { return b == 0xAB; })) << c.what;
  }
  // The largest representable values are accepted.
  LowStatePacket p = sampleLowState();
  p.bms.cell_voltage_mv[4] = 8191;  // 255 x 32 = 8160 after truncation
  p.motors[3].ddq = 32767.0f;
  p.motors[3].ddq_raw = -32768.0f;
  LowStatePacket out;
  const LowStateBytes bytes = encodeOrFail(p);
  ASSERT_EQ(decodeLowState(bytes.data(), bytes.size(), CrcAccept::kPlain, out), PacketError::kNone);
  EXPECT_EQ(out.bms.cell_voltage_mv[4], 8160);
  EXPECT_EQ(out.motors[3].ddq, 32767.0f);
  EXPECT_EQ(out.motors[3].ddq_raw, -32768.0f);
}

TEST(Go1LowState, ErrorsHaveReadableNames) {
  EXPECT_EQ(toString(PacketError::kNone), "none");
  EXPECT_EQ(toString(PacketError::kWrongSize), "wrong size");
  EXPECT_EQ(toString(PacketError::kBadCrc), "bad CRC");
  EXPECT_EQ(toString(PacketError::kOutOfRange), "value out of range");
  EXPECT_EQ(toString(PacketError::kNonFinite), "non-finite value");
}

}  // namespace
}  // namespace quietstep::robot::go1
