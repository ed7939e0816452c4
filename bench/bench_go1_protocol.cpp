// Cost of the Go1 low-level codec per 2 ms control tick: encoding one LowCmd, decoding one
// LowState (plain CRC, the official library's form), and the CRC over a LowState's 200 words alone.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>

#include "quietstep/robot/go1/go1_protocol.h"

namespace {

using namespace quietstep::robot::go1;

// A standing-like command on the 12 joints: servo, gains, some feedforward.
LowCmdPacket standingCommand() {
  LowCmdPacket p;
  const float q_stand[3] = {0.0f, 0.9f, -1.8f};
  for (int i = 0; i < 12; ++i) {
    p.motors[i].q = q_stand[i % 3];
    p.motors[i].dq = 0.0f;
    p.motors[i].tau = 0.65f * static_cast<float>(i % 3) - 0.3f;
    p.motors[i].kp = 20.0f;
    p.motors[i].kd = 0.5f;
  }
  return p;
}

LowStateBytes someStateBytes() {
  LowStatePacket p;
  p.imu.quaternion = {std::cos(0.05f), std::sin(0.05f), 0.0f, 0.0f};
  p.imu.accelerometer = {0.1f, -0.2f, 9.8f};
  for (int i = 0; i < 12; ++i) {
    p.motors[i].q = 0.1f * static_cast<float>(i) - 0.6f;
    p.motors[i].dq = 0.05f * static_cast<float>(i);
    p.motors[i].tau_est = 1.5f;
  }
  p.foot_force = {120, 130, 110, 125};
  LowStateBytes bytes{};
  if (encodeLowState(p, CrcForm::kPlain, bytes) != PacketError::kNone) std::abort();
  return bytes;
}

void BM_EncodeLowCmd(benchmark::State& state) {
  LowCmdPacket p = standingCommand();
  LowCmdBytes out{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(p);
    benchmark::DoNotOptimize(encodeLowCmd(p, CrcForm::kPlain, out));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_EncodeLowCmd);

void BM_DecodeLowStatePlainCrc(benchmark::State& state) {
  const LowStateBytes bytes = someStateBytes();
  LowStatePacket out;
  for (auto _ : state) {
    benchmark::DoNotOptimize(bytes);
    benchmark::DoNotOptimize(decodeLowState(bytes.data(), bytes.size(), CrcAccept::kPlain, out));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_DecodeLowStatePlainCrc);

void BM_CrcLowState200Words(benchmark::State& state) {
  const LowStateBytes bytes = someStateBytes();
  for (auto _ : state) {
    benchmark::DoNotOptimize(bytes);
    benchmark::DoNotOptimize(crc32Words(bytes.data(), 200));
  }
}
BENCHMARK(BM_CrcLowState200Words);

}  // namespace

BENCHMARK_MAIN();
