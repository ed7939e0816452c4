// Randomised robustness test of both decoders (this machine has no libFuzzer): hundreds of
// thousands of mutations of valid packets with a fixed seed. Nothing may crash (run it under
// the asan preset too), and no corrupted packet may be accepted: whatever a decoder accepts
// must carry exactly the original covered bytes, unless the mutation deliberately resealed the CRC.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "go1_test_support.h"
#include "quietstep/robot/go1/go1_protocol.h"

namespace quietstep::robot::go1 {
namespace {

constexpr int kMutationsPerPacketType = 200000;

using Bytes = std::vector<std::uint8_t>;

// The two packet types behind one shape, so one mutation loop serves both.
struct LowStateCodec {
  static constexpr std::size_t kSize = kLowStateSize, kCovered = 800, kCrcAt = 803;
  using Packet = LowStatePacket;
  static Bytes encode(const Packet& p, CrcForm form) {
    LowStateBytes b{};
    EXPECT_EQ(encodeLowState(p, form, b), PacketError::kNone);
    return Bytes(b.begin(), b.end());
  }
  static PacketError decode(const Bytes& b, Packet& out) {
    return decodeLowState(b.data(), b.size(), CrcAccept::kEither, out);
  }
  static Packet sample() { return test::sampleLowState(); }
  // The motor slots' reserve bytes (+24..+31): not in the struct, written as zero.
  static bool slotReserve(std::size_t at) { return at >= 75 && at < 715 && (at - 75) % 32 >= 24; }
};

struct LowCmdCodec {
  static constexpr std::size_t kSize = kLowCmdSize, kCovered = 608, kCrcAt = 610;
  using Packet = LowCmdPacket;
  static Bytes encode(const Packet& p, CrcForm form) {
    LowCmdBytes b{};
    EXPECT_EQ(encodeLowCmd(p, form, b), PacketError::kNone);
    return Bytes(b.begin(), b.end());
  }
  static PacketError decode(const Bytes& b, Packet& out) {
    return decodeLowCmd(b.data(), b.size(), CrcAccept::kEither, out);
  }
  static Packet sample() { return test::sampleLowCmd(); }
  // The motor slots' reserve bytes (+15..+26): not in the struct, written as zero.
  static bool slotReserve(std::size_t at) { return at >= 22 && at < 562 && (at - 22) % 27 >= 15; }
};

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(rng_() % n); }
  std::uint8_t byte() { return static_cast<std::uint8_t>(rng_()); }

  Bytes randomBytes(std::size_t n) {
    Bytes b(n);
    for (auto& x : b) x = byte();
    return b;
  }

  // One random corruption of `b` (never a deliberate CRC fix-up).
  void corrupt(Bytes& b, std::size_t packet_size) {
    switch (below(6)) {
      case 0:  // flip 1..8 bits
        for (std::size_t k = 1 + below(8); k > 0; --k) {
          const std::size_t bit = below(8 * b.size());
          b[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
        }
        break;
      case 1:  // set 1..4 bytes to random values
        for (std::size_t k = 1 + below(4); k > 0; --k) b[below(b.size())] = byte();
        break;
      case 2:  // truncate
        b.resize(below(b.size()));
        break;
      case 3: {  // extend
        const Bytes tail = randomBytes(1 + below(64));
        b.insert(b.end(), tail.begin(), tail.end());
        break;
      }
      case 4: {  // overwrite a span
        const std::size_t start = below(b.size()), length = 1 + below(std::min<std::size_t>(64, b.size() - start));
        for (std::size_t i = start; i < start + length; ++i) b[i] = byte();
        break;
      }
      default: {  // a random buffer, half of them with the right size, head and flag
        const bool plausible = below(2) == 0;
        b = randomBytes(plausible ? packet_size : below(2 * packet_size + 1));
        if (plausible) b[0] = kHead0, b[1] = kHead1, b[2] = kLowLevelFlag;
        break;
      }
    }
  }

 private:
  std::mt19937_64 rng_;
};

template <typename Codec>
void fuzzDecoder(std::uint64_t seed) {
  Mutator mutate(seed);
  const Bytes originals[2] = {Codec::encode(Codec::sample(), CrcForm::kPlain),
                              Codec::encode(Codec::sample(), CrcForm::kObfuscated)};
  PacketStats corrupted_stats, resealed_stats;
  std::uint64_t accepted_uncovered_only = 0;
  for (int i = 0; i < kMutationsPerPacketType; ++i) {
    const Bytes& original = originals[mutate.below(2)];
    Bytes b = original;
    // One in eight is resealed after a few byte changes: a valid CRC over changed values, to drive
    // the value checks. The rest are plain corruptions.
    const bool reseal = mutate.below(8) == 0;
    if (reseal) {
      for (std::size_t k = 1 + mutate.below(4); k > 0; --k) b[3 + mutate.below(Codec::kCovered - 3)] = mutate.byte();
      test::sealPlain(b.data(), Codec::kSize, Codec::kCrcAt);
    } else {
      mutate.corrupt(b, Codec::kSize);
    }
    typename Codec::Packet out;
    const PacketError e = Codec::decode(b, out);
    (reseal ? resealed_stats : corrupted_stats).count(e);
    if (e != PacketError::kNone) continue;
    // Accepted: re-encoding what was decoded must reproduce the covered bytes received (but for
    // the motor slots' reserve bytes, which the struct does not carry).
    const Bytes again = Codec::encode(out, CrcForm::kPlain);
    for (std::size_t at = 0; at < Codec::kCovered; ++at)
      ASSERT_TRUE(again[at] == b[at] || (reseal && Codec::slotReserve(at))) << "iteration " << i << " byte " << at;
    if (reseal) continue;
    // A corrupted packet may be accepted only if the corruption missed every covered byte.
    ASSERT_EQ(b.size(), Codec::kSize) << "iteration " << i;
    ASSERT_TRUE(std::equal(original.begin(), original.begin() + Codec::kCovered, b.begin()))
        << "corrupted packet accepted, iteration " << i;
    ++accepted_uncovered_only;
  }
  // Nearly every corruption is refused; the few accepted ones touched only uncovered reserve bytes.
  EXPECT_EQ(corrupted_stats.accepted, accepted_uncovered_only);
  EXPECT_LT(accepted_uncovered_only, corrupted_stats.refusedTotal() / 50);
  EXPECT_GT(corrupted_stats.refused[static_cast<int>(PacketError::kWrongSize)], 0u);
  EXPECT_GT(corrupted_stats.refused[static_cast<int>(PacketError::kBadCrc)], 0u);
  EXPECT_GT(corrupted_stats.refused[static_cast<int>(PacketError::kBadHead)], 0u);
  EXPECT_GT(resealed_stats.accepted, 0u);
  EXPECT_EQ(corrupted_stats.accepted + corrupted_stats.refusedTotal() + resealed_stats.accepted +
                resealed_stats.refusedTotal(),
            static_cast<std::uint64_t>(kMutationsPerPacketType));
  std::printf(
      "  corrupted: %llu refused, %llu accepted (uncovered bytes only); resealed: %llu accepted, %llu refused\n",
      static_cast<unsigned long long>(corrupted_stats.refusedTotal()),
      static_cast<unsigned long long>(corrupted_stats.accepted),
      static_cast<unsigned long long>(resealed_stats.accepted),
      static_cast<unsigned long long>(resealed_stats.refusedTotal()));
}

TEST(Go1Fuzz, LowStateDecoderAcceptsNoCorruptedPacket) { fuzzDecoder<LowStateCodec>(0x5EED0001u); }

TEST(Go1Fuzz, LowCmdDecoderAcceptsNoCorruptedPacket) { fuzzDecoder<LowCmdCodec>(0x5EED0002u); }

}  // namespace
}  // namespace quietstep::robot::go1
