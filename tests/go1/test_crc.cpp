// The Go1 CRC (docs/references.md [go1-sdk]) against an independent bit-by-bit reference, catalogued check
// values and the algebraic residue property of a CRC without final XOR.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "go1_test_support.h"
#include "quietstep/robot/go1/go1_protocol.h"

namespace quietstep::robot::go1 {
namespace {

using test::referenceCrcBytes;
using test::referenceCrcWords;

TEST(Go1Crc, ReferenceMatchesTheCataloguedCheckValue) {
  // CRC-32/MPEG-2 check value from the CRC catalogue: "123456789" fed byte-wise, MSB first.
  const std::vector<std::uint8_t> ascii = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(referenceCrcBytes(ascii), 0x0376E6E7u);
}

TEST(Go1Crc, SingleWordMatchesTheStm32HardwareValue) {
  // The STM32 CRC unit (the algorithm the Go1 firmware uses) fed the word 0x12345678 returns
  // 0xDF8A8A2B, the value quoted for that peripheral. In memory that word is 78 56 34 12.
  const std::uint8_t word[4] = {0x78, 0x56, 0x34, 0x12};
  EXPECT_EQ(crc32Words(word, 1), 0xDF8A8A2Bu);
  EXPECT_EQ(referenceCrcWords(word, 1), 0xDF8A8A2Bu);
}

TEST(Go1Crc, WordWiseFeedingIsByteWiseOverBigEndianWords) {
  // "4321" "8765" as little-endian words are 0x31323334, 0x35363738: fed from bit 31 down they
  // are the bytes "12345678", whose byte-wise CRC the reference gives.
  const std::uint8_t words[8] = {'4', '3', '2', '1', '8', '7', '6', '5'};
  const std::vector<std::uint8_t> ascii = {'1', '2', '3', '4', '5', '6', '7', '8'};
  EXPECT_EQ(crc32Words(words, 2), referenceCrcBytes(ascii));
}

TEST(Go1Crc, NoWordsLeavesTheInitialValue) {
  const std::uint8_t unused = 0;
  EXPECT_EQ(crc32Words(&unused, 0), 0xFFFFFFFFu);
}

TEST(Go1Crc, MatchesTheReferenceOnRandomBuffers) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  for (std::size_t words : {1u, 2u, 3u, 17u, 152u, 200u, 255u}) {
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<std::uint8_t> buf(4 * words);
      for (auto& b : buf) b = static_cast<std::uint8_t>(byte(rng));
      ASSERT_EQ(crc32Words(buf.data(), words), referenceCrcWords(buf.data(), words)) << words << " words";
    }
  }
}

TEST(Go1Crc, AppendingTheCrcAsAWordLeavesZero) {
  // Without reflection or final XOR, the CRC of a message followed by its own CRC (fed MSB first,
  // i.e. as one more little-endian word holding the value) is zero.
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<std::uint8_t> buf(4 * 152 + 4);
    for (std::size_t i = 0; i < 4 * 152; ++i) buf[i] = static_cast<std::uint8_t>(byte(rng));
    test::setU32(buf.data(), 4 * 152, crc32Words(buf.data(), 152));
    EXPECT_EQ(crc32Words(buf.data(), 153), 0u);
  }
}

TEST(Go1Crc, DetectsEverySingleBitFlip) {
  // A CRC with a non-trivial polynomial detects every single-bit error.
  std::vector<std::uint8_t> buf(800);
  for (std::size_t i = 0; i < buf.size(); ++i) buf[i] = static_cast<std::uint8_t>(i * 31 + 5);
  const std::uint32_t good = crc32Words(buf.data(), 200);
  for (std::size_t bit = 0; bit < 8 * buf.size(); ++bit) {
    buf[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    ASSERT_NE(crc32Words(buf.data(), 200), good) << "bit " << bit;
    buf[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
  }
}

}  // namespace
}  // namespace quietstep::robot::go1
