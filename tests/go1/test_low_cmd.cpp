// LowCmd (614 bytes on the wire, docs/references.md [go1-sdk]): round trips, byte vectors built by hand from the
// documented offsets, and every malformed or unrepresentable command refused with its reason.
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

using test::sampleLowCmd;

constexpr std::size_t kCrcAt = 610;
constexpr std::size_t kCovered = 608;  // 152 words

// Offset of field `field` of motor slot `slot` (27-byte slots from 22).
constexpr std::size_t motorAt(int slot, std::size_t field) { return 22 + 27 * static_cast<std::size_t>(slot) + field; }

LowCmdBytes encodeOrFail(const LowCmdPacket& p, CrcForm form = CrcForm::kPlain) {
  LowCmdBytes bytes{};
  EXPECT_EQ(encodeLowCmd(p, form, bytes), PacketError::kNone);
  return bytes;
}

PacketError decode(const std::uint8_t* data, std::size_t size, CrcAccept accept = CrcAccept::kEither) {
  LowCmdPacket out;
  return decodeLowCmd(data, size, accept, out);
}

TEST(Go1LowCmd, RoundTripKeepsEveryFieldWithTruncatedFixedPoint) {
  const LowCmdPacket in = sampleLowCmd();
  for (CrcForm form : {CrcForm::kPlain, CrcForm::kObfuscated}) {
    const LowCmdBytes bytes = encodeOrFail(in, form);
    LowCmdPacket out;
    out.reserve = 1;
    ASSERT_EQ(decodeLowCmd(bytes.data(), bytes.size(), CrcAccept::kEither, out), PacketError::kNone);
    LowCmdPacket expected = in;
    for (MotorCommand& m : expected.motors) {
      m.tau = test::truncatedFixed(m.tau, 256.0);
      m.kp = test::truncatedFixed(m.kp, 32.0);
      m.kd = test::truncatedFixed(m.kd, 16.0);
    }
    test::expectSameCommand(out, expected);
    // Decoding then encoding reproduces the wire bytes exactly.
    EXPECT_EQ(encodeOrFail(out, form), bytes);
  }
}

TEST(Go1LowCmd, FixedPointTruncatesTowardZero) {
  LowCmdPacket p;
  p.motors[0].tau = 0.01f;          // 2.56 -> 2
  p.motors[1].tau = -0.01f;         // -2.56 -> -2, not -3
  p.motors[2].tau = 127.99609375f;  // 32767 / 256, the largest
  p.motors[3].tau = -127.99609375f;
  p.motors[4].kp = 20.03f;       // 640.96 -> 640
  p.motors[5].kp = 1023.96875f;  // 32767 / 32
  p.motors[6].kd = 0.06f;        // 0.96 -> 0
  p.motors[7].kd = 2047.9375f;   // 32767 / 16
  LowCmdPacket out;
  const LowCmdBytes bytes = encodeOrFail(p);
  ASSERT_EQ(decodeLowCmd(bytes.data(), bytes.size(), CrcAccept::kPlain, out), PacketError::kNone);
  EXPECT_EQ(out.motors[0].tau, 2.0f / 256.0f);
  EXPECT_EQ(out.motors[1].tau, -2.0f / 256.0f);
  EXPECT_EQ(out.motors[2].tau, 127.99609375f);
  EXPECT_EQ(out.motors[3].tau, -127.99609375f);
  EXPECT_EQ(out.motors[4].kp, 20.0f);
  EXPECT_EQ(out.motors[5].kp, 1023.96875f);
  EXPECT_EQ(out.motors[6].kd, 0.0f);
  EXPECT_EQ(out.motors[7].kd, 2047.9375f);
  // The raw int16 values on the wire.
  EXPECT_EQ(bytes[motorAt(1, 9)], 0xFE);  // -2 = 0xFFFE
  EXPECT_EQ(bytes[motorAt(1, 10)], 0xFF);
  EXPECT_EQ(bytes[motorAt(2, 9)], 0xFF);  // 32767 = 0x7FFF
  EXPECT_EQ(bytes[motorAt(2, 10)], 0x7F);
}

// The default command (InitCmdData: servo, PosStopF, VelStopF, zero gains) plus a few fields, as
// bytes written down from the offset tables.
struct HandBuilt {
  LowCmdPacket packet;
  std::vector<std::uint8_t> bytes;
};

HandBuilt handBuiltCommand() {
  HandBuilt h;
  LowCmdPacket& p = h.packet;
  std::vector<std::uint8_t>& b = h.bytes;
  b.assign(kLowCmdSize, 0);
  b[0] = 0xFE;
  b[1] = 0xEF;
  b[2] = 0xFF;
  for (int i = 0; i < kMotorSlots; ++i) {
    b[motorAt(i, 0)] = 0x0A;
    const std::uint8_t pos_stop[4] = {0xB9, 0xD2, 0xFF, 0x4E};  // 2.146e9f = 0x4EFFD2B9
    const std::uint8_t vel_stop[4] = {0x00, 0x00, 0x7A, 0x46};  // 16000.0f = 0x467A0000
    for (int k = 0; k < 4; ++k) {
      b[motorAt(i, 1) + k] = pos_stop[k];
      b[motorAt(i, 5) + k] = vel_stop[k];
    }
  }
  p.sn[0] = 0x01020304u;  // @4, little-endian
  b[4] = 0x04, b[5] = 0x03, b[6] = 0x02, b[7] = 0x01;
  p.bandwidth = 0x3AC0;  // @20
  b[20] = 0xC0, b[21] = 0x3A;
  p.motors[3].kp = 20.0f;  // 640 = 0x0280 @22+3*27+11 = 114
  b[114] = 0x80, b[115] = 0x02;
  p.motors[0].tau = -0.65f;  // trunc(-166.4) = -166 = 0xFF5A @22+9 = 31
  b[31] = 0x5A, b[32] = 0xFF;
  p.motors[11].kd = 2.0f;  // 32 @22+11*27+13 = 332
  b[332] = 0x20, b[333] = 0x00;
  p.motors[5].mode = kModeDamping;  // @22+5*27 = 157
  b[157] = 0x00;
  p.motors[5].q = -1.5f;  // 0xBFC00000 @158
  b[158] = 0x00, b[159] = 0x00, b[160] = 0xC0, b[161] = 0xBF;
  p.motors[7].dq = 0.5f;  // 0x3F000000 @22+7*27+5 = 216
  b[216] = 0x00, b[217] = 0x00, b[218] = 0x00, b[219] = 0x3F;
  p.bms[0] = 0xA5;  // @562
  b[562] = 0xA5;
  p.wireless_remote[39] = 0x77;  // @566+39 = 605
  b[605] = 0x77;
  p.reserve = 0x11223344u;  // @606
  b[606] = 0x44, b[607] = 0x33, b[608] = 0x22, b[609] = 0x11;
  return h;
}

TEST(Go1LowCmd, EncodesTheHandBuiltBytesWithPlainCrc) {
  HandBuilt h = handBuiltCommand();
  test::sealPlain(h.bytes.data(), kLowCmdSize, kCrcAt);
  const LowCmdBytes encoded = encodeOrFail(h.packet, CrcForm::kPlain);
  EXPECT_EQ(std::vector<std::uint8_t>(encoded.begin(), encoded.end()), h.bytes);
  // The CRC covers bytes 0..607 and sits at 610, little-endian.
  const std::uint32_t crc = test::referenceCrcWords(h.bytes.data(), 152);
  EXPECT_EQ(encoded[610], crc & 0xFF);
  EXPECT_EQ(encoded[613], crc >> 24);
}

TEST(Go1LowCmd, EncodesTheHandBuiltBytesWithObfuscatedCrc) {
  HandBuilt h = handBuiltCommand();
  const std::uint32_t x = test::referenceCrcWords(h.bytes.data(), 152) ^ 0xEDCAB9DEu;
  const LowCmdBytes encoded = encodeOrFail(h.packet, CrcForm::kObfuscated);
  // [b1, b2, b3, b0] of crc ^ 0xEDCAB9DE.
  EXPECT_EQ(encoded[610], (x >> 8) & 0xFF);
  EXPECT_EQ(encoded[611], (x >> 16) & 0xFF);
  EXPECT_EQ(encoded[612], (x >> 24) & 0xFF);
  EXPECT_EQ(encoded[613], x & 0xFF);
  test::sealObfuscated(h.bytes.data(), kLowCmdSize, kCrcAt);
  EXPECT_EQ(std::vector<std::uint8_t>(encoded.begin(), encoded.end()), h.bytes);
}

TEST(Go1LowCmd, DecodesTheHandBuiltBytes) {
  HandBuilt h = handBuiltCommand();
  test::sealPlain(h.bytes.data(), kLowCmdSize, kCrcAt);
  LowCmdPacket out;
  ASSERT_EQ(decodeLowCmd(h.bytes.data(), h.bytes.size(), CrcAccept::kPlain, out), PacketError::kNone);
  LowCmdPacket expected = h.packet;
  expected.motors[0].tau = -166.0f / 256.0f;
  test::expectSameCommand(out, expected);
}

TEST(Go1LowCmd, DecoderAcceptsOnlyTheRequestedCrcForm) {
  const LowCmdBytes plain = encodeOrFail(sampleLowCmd(), CrcForm::kPlain);
  const LowCmdBytes obfuscated = encodeOrFail(sampleLowCmd(), CrcForm::kObfuscated);
  EXPECT_NE(plain, obfuscated);
  EXPECT_EQ(decode(plain.data(), plain.size(), CrcAccept::kPlain), PacketError::kNone);
  EXPECT_EQ(decode(plain.data(), plain.size(), CrcAccept::kObfuscated), PacketError::kBadCrc);
  EXPECT_EQ(decode(plain.data(), plain.size(), CrcAccept::kEither), PacketError::kNone);
  EXPECT_EQ(decode(obfuscated.data(), obfuscated.size(), CrcAccept::kPlain), PacketError::kBadCrc);
  EXPECT_EQ(decode(obfuscated.data(), obfuscated.size(), CrcAccept::kObfuscated), PacketError::kNone);
  EXPECT_EQ(decode(obfuscated.data(), obfuscated.size(), CrcAccept::kEither), PacketError::kNone);
}

TEST(Go1LowCmd, MalformedDatagramsAreRejectedWithTheirReasonAndCounted) {
  const LowCmdBytes good = encodeOrFail(sampleLowCmd());
  PacketStats stats;
  auto check = [&](std::vector<std::uint8_t> bytes, PacketError expected, const char* what) {
    LowCmdPacket out = sampleLowCmd();
    out.reserve = 42;
    const PacketError e = decodeLowCmd(bytes.data(), bytes.size(), CrcAccept::kEither, out);
    EXPECT_EQ(e, expected) << what << ": got " << toString(e);
    if (e != PacketError::kNone) {
      EXPECT_EQ(out.reserve, 42u) << what << ": output written on refusal";
    }
    stats.count(e);
  };
  const std::vector<std::uint8_t> base(good.begin(), good.end());
  check(base, PacketError::kNone, "the good packet");
  check({}, PacketError::kWrongSize, "empty");
  check(std::vector<std::uint8_t>(base.begin(), base.end() - 1), PacketError::kWrongSize, "one byte short");
  std::vector<std::uint8_t> longer = base;
  longer.push_back(0);
  check(longer, PacketError::kWrongSize, "one byte long");
  check(std::vector<std::uint8_t>(kLowStateSize, 0), PacketError::kWrongSize, "a LowState-sized datagram");
  LowCmdPacket unused;
  EXPECT_EQ(decodeLowCmd(nullptr, 0, CrcAccept::kEither, unused), PacketError::kWrongSize);
  EXPECT_EQ(decodeLowCmd(nullptr, kLowCmdSize, CrcAccept::kEither, unused), PacketError::kWrongSize);

  std::vector<std::uint8_t> head = base;
  head[1] = 0xEE;
  check(head, PacketError::kBadHead, "bad head");
  std::vector<std::uint8_t> flag = base;
  flag[2] = 0xEE;  // the high-level flag
  check(flag, PacketError::kBadLevelFlag, "high-level flag, stale CRC");
  test::sealPlain(flag.data(), kLowCmdSize, kCrcAt);
  check(flag, PacketError::kBadLevelFlag, "high-level flag, valid CRC");

  EXPECT_EQ(stats.accepted, 1u);
  EXPECT_EQ(stats.refused[static_cast<int>(PacketError::kWrongSize)], 4u);
  EXPECT_EQ(stats.refused[static_cast<int>(PacketError::kBadHead)], 1u);
  EXPECT_EQ(stats.refused[static_cast<int>(PacketError::kBadLevelFlag)], 2u);
  EXPECT_EQ(stats.refusedTotal(), 7u);
}

TEST(Go1LowCmd, EveryBitFlipInTheCoveredBytesOrTheCrcIsRejected) {
  const LowCmdBytes good = encodeOrFail(sampleLowCmd(), CrcForm::kObfuscated);
  PacketStats stats;
  for (std::size_t byte = 0; byte < kLowCmdSize; ++byte) {
    if (byte >= kCovered && byte < kCrcAt) continue;  // the two reserve bytes the CRC does not cover
    for (int bit = 0; bit < 8; ++bit) {
      LowCmdBytes bad = good;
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
  EXPECT_EQ(stats.refused[static_cast<int>(PacketError::kBadCrc)], 8u * (608 - 3 + 4));
}

TEST(Go1LowCmd, TheLastTwoReserveBytesAreNotCovered) {
  // The documented coverage (152 words = bytes 0..607) leaves bytes 608, 609 unprotected: a change
  // there is accepted and shows in `reserve` only.
  LowCmdBytes bytes = encodeOrFail(sampleLowCmd());
  bytes[609] ^= 0x80;
  LowCmdPacket out;
  ASSERT_EQ(decodeLowCmd(bytes.data(), bytes.size(), CrcAccept::kPlain, out), PacketError::kNone);
  EXPECT_EQ(out.reserve, sampleLowCmd().reserve ^ 0x80000000u);
}

// Edits one field of the good packet's bytes, reseals the CRC, and expects `expected`.
void expectFieldRejected(const std::function<void(std::uint8_t*)>& edit, PacketError expected, const char* what) {
  LowCmdBytes bytes = encodeOrFail(sampleLowCmd());
  edit(bytes.data());
  test::sealPlain(bytes.data(), kLowCmdSize, kCrcAt);
  LowCmdPacket out;
  out.reserve = 42;
  const PacketError e = decodeLowCmd(bytes.data(), bytes.size(), CrcAccept::kPlain, out);
  EXPECT_EQ(e, expected) << what << ": got " << toString(e);
  EXPECT_EQ(out.reserve, 42u) << what;
}

TEST(Go1LowCmd, DecoderRejectsValuesNoCommandMayCarry) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  expectFieldRejected([&](std::uint8_t* b) { test::setF32(b, motorAt(6, 1), nan); }, PacketError::kNonFinite, "NaN q");
  expectFieldRejected([&](std::uint8_t* b) { test::setF32(b, motorAt(19, 5), -inf); }, PacketError::kNonFinite,
                      "-inf dq in an unused slot");
  expectFieldRejected([](std::uint8_t* b) { b[motorAt(2, 0)] = 0x08; }, PacketError::kOutOfRange, "mode 0x08");
  expectFieldRejected([](std::uint8_t* b) { test::setU16(b, motorAt(4, 11), 0xFFFF); }, PacketError::kOutOfRange,
                      "negative kp");
  expectFieldRejected([](std::uint8_t* b) { test::setU16(b, motorAt(4, 13), 0x8000); }, PacketError::kOutOfRange,
                      "negative kd");
  expectFieldRejected([](std::uint8_t* b) { test::setU16(b, motorAt(0, 9), 0x8000); }, PacketError::kOutOfRange,
                      "tau -128 (|tau| < 128 both ways)");
  // Non-finite takes precedence over out of range.
  expectFieldRejected(
      [&](std::uint8_t* b) {
        b[motorAt(0, 0)] = 0x77;
        test::setF32(b, motorAt(9, 1), nan);
      },
      PacketError::kNonFinite, "bad mode and NaN");
}

TEST(Go1LowCmd, EncoderRefusesWhatTheWireCannotCarryAndLeavesTheOutputUntouched) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  struct Case {
    const char* what;
    std::function<void(LowCmdPacket&)> edit;
    PacketError expected;
  };
  const std::vector<Case> cases = {
      {"tau 128", [](LowCmdPacket& p) { p.motors[0].tau = 128.0f; }, PacketError::kOutOfRange},
      {"tau -128", [](LowCmdPacket& p) { p.motors[1].tau = -128.0f; }, PacketError::kOutOfRange},
      {"tau 200", [](LowCmdPacket& p) { p.motors[2].tau = 200.0f; }, PacketError::kOutOfRange},
      {"kp -0.01", [](LowCmdPacket& p) { p.motors[3].kp = -0.01f; }, PacketError::kOutOfRange},
      {"kp 1024", [](LowCmdPacket& p) { p.motors[4].kp = 1024.0f; }, PacketError::kOutOfRange},
      {"kd -1", [](LowCmdPacket& p) { p.motors[5].kd = -1.0f; }, PacketError::kOutOfRange},
      {"kd 2048", [](LowCmdPacket& p) { p.motors[6].kd = 2048.0f; }, PacketError::kOutOfRange},
      {"mode 0x08", [](LowCmdPacket& p) { p.motors[7].mode = 0x08; }, PacketError::kOutOfRange},
      {"mode in an unused slot", [](LowCmdPacket& p) { p.motors[15].mode = 0x01; }, PacketError::kOutOfRange},
      {"NaN q", [&](LowCmdPacket& p) { p.motors[8].q = nan; }, PacketError::kNonFinite},
      {"inf dq", [&](LowCmdPacket& p) { p.motors[9].dq = inf; }, PacketError::kNonFinite},
      {"NaN tau", [&](LowCmdPacket& p) { p.motors[10].tau = nan; }, PacketError::kNonFinite},
      {"inf kp", [&](LowCmdPacket& p) { p.motors[11].kp = inf; }, PacketError::kNonFinite},
      {"NaN kd", [&](LowCmdPacket& p) { p.motors[12].kd = nan; }, PacketError::kNonFinite},
      {"high-level flag", [](LowCmdPacket& p) { p.level_flag = 0xEE; }, PacketError::kBadLevelFlag},
  };
  for (const Case& c : cases) {
    LowCmdPacket p = sampleLowCmd();
    c.edit(p);
    LowCmdBytes out;
    out.fill(0xAB);
    EXPECT_EQ(encodeLowCmd(p, CrcForm::kPlain, out), c.expected) << c.what;
    EXPECT_TRUE(std::all_of(out.begin(), out.end(), [](std::uint8_t b) { return b == 0xAB; })) << c.what;
  }
}

TEST(Go1LowCmd, StopSentinelsAndDampingAreLegal) {
  LowCmdPacket p;  // all slots: servo, PosStopF, VelStopF
  p.motors[0].mode = kModeDamping;
  p.motors[0].kd = 0.5f;
  LowCmdPacket out;
  const LowCmdBytes bytes = encodeOrFail(p);
  ASSERT_EQ(decodeLowCmd(bytes.data(), bytes.size(), CrcAccept::kPlain, out), PacketError::kNone);
  EXPECT_EQ(out.motors[0].mode, kModeDamping);
  EXPECT_EQ(out.motors[0].kd, 0.5f);
  EXPECT_EQ(out.motors[1].q, 2.146e9f);
  EXPECT_EQ(out.motors[1].dq, 16000.0f);
}

}  // namespace
}  // namespace quietstep::robot::go1
