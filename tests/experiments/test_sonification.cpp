// The sonification of a run: knocks scaled by the square root of the touchdown energy (as the
// impact proxy), the motor track equal to the high-passed torque sum, and the WAV file.
#include "quietstep/experiments/sonification.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace quietstep::experiments {
namespace {

constexpr double kPi = 3.14159265358979323846;

robot::TouchdownEvent touchdown(double time, double speed) {
  robot::TouchdownEvent e;
  e.time_s = time;
  e.normal_speed_mps = speed;
  e.effective_mass_kg = 0.5;
  return e;
}

float peakBetween(const std::vector<float>& audio, int rate, double t0, double t1) {
  float peak = 0.0f;
  for (size_t i = static_cast<size_t>(t0 * rate); i < std::min(audio.size(), static_cast<size_t>(t1 * rate)); ++i)
    peak = std::max(peak, std::abs(audio[i]));
  return peak;
}

TEST(Sonification, HalvingTheTouchdownSpeedHalvesTheKnock) {
  const MotorSoundTrack silent(0.002);
  const SonificationSettings settings;
  const std::vector<float> fast = sonify({touchdown(0.5, 0.8)}, silent, 0.0, 1.0, settings);
  const std::vector<float> slow = sonify({touchdown(0.5, 0.4)}, silent, 0.0, 1.0, settings);
  ASSERT_EQ(fast.size(), 16000u);
  EXPECT_EQ(peakBetween(fast, 16000, 0.0, 0.5), 0.0f) << "nothing before the touchdown";
  EXPECT_EQ(peakBetween(fast, 16000, 0.6, 1.0), 0.0f) << "the knock has died away after 72 ms";
  const float peak_fast = peakBetween(fast, 16000, 0.5, 0.6);
  EXPECT_GT(peak_fast, 0.1f);
  // Amplitude knock_gain * sqrt(m v^2 / 2): a speed ratio of 2 is an amplitude ratio of 2 (-6 dB).
  EXPECT_NEAR(peak_fast / peakBetween(slow, 16000, 0.5, 0.6), 2.0, 1e-5);
  EXPECT_LE(peak_fast, settings.knock_gain * std::sqrt(0.5 * 0.5 * 0.8 * 0.8) + 1e-6);
}

TEST(Sonification, TheMotorTrackIsTheHighPassedTorqueSumInterpolated) {
  const double dt = 0.002;
  MotorSoundTrack motors(dt);
  metrics::HighPassFilter hp_a(20.0, dt), hp_b(20.0, dt);
  std::vector<double> expected;
  for (int k = 0; k < 500; ++k) {
    Vec12 tau = Vec12::Constant(2.0);
    tau[1] += 3.0 * std::sin(2.0 * kPi * 100.0 * k * dt);
    tau[7] += -1.5 * std::sin(2.0 * kPi * 60.0 * k * dt);
    motors.add(tau);
    expected.push_back(hp_a.filter(tau[1]) + hp_b.filter(tau[7]));
  }
  SonificationSettings settings;
  settings.motor_gain = 0.1;
  const std::vector<float> audio = sonify({}, motors, 0.0, 0.9, settings);
  // On the control ticks (every 32 audio samples at 16 kHz) the audio is the track itself.
  for (int k = 0; k < 450; k += 7)
    EXPECT_NEAR(audio[static_cast<size_t>(32 * k)], std::clamp(0.1 * expected[static_cast<size_t>(k)], -1.0, 1.0), 1e-6)
        << k;
  // Half way between two ticks: their mean.
  EXPECT_NEAR(audio[32 * 100 + 16], 0.05 * (expected[100] + expected[101]), 1e-6);
}

TEST(Sonification, RejectsBadSettings) {
  const MotorSoundTrack motors(0.002);
  SonificationSettings bad;
  bad.sample_rate = 0;
  EXPECT_THROW(sonify({}, motors, 0.0, 1.0, bad), std::invalid_argument);
  EXPECT_THROW(sonify({}, motors, 1.0, 1.0), std::invalid_argument);
}

TEST(Sonification, AWindowStartsAtItsStartTime) {
  const MotorSoundTrack silent(0.002);
  const std::vector<float> whole = sonify({touchdown(2.3, 0.6)}, silent, 0.0, 3.0);
  const std::vector<float> window = sonify({touchdown(2.3, 0.6)}, silent, 2.0, 3.0);
  ASSERT_EQ(window.size(), 16000u);
  for (size_t i = 0; i < window.size(); ++i) ASSERT_NEAR(window[i], whole[32000 + i], 1e-6) << i;
  const std::vector<float> ab = concatenate(window, 0.5, window, 16000);
  ASSERT_EQ(ab.size(), 40000u);
  EXPECT_EQ(ab[16000 + 4000], 0.0f);
  EXPECT_EQ(ab[24000 + 5000], window[5000]);
}

TEST(Wav, RoundTripKeepsTheSamplesAndTheRateAndClips) {
  const std::string path = (std::filesystem::temp_directory_path() / "quietstep_wav_test.wav").string();
  const std::vector<float> samples = {0.0f, 0.5f, -0.25f, 1.0f, -1.0f, 2.0f, -3.0f};
  writeWav(path, samples, 22050);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  EXPECT_EQ(std::filesystem::file_size(path), 44u + 2u * samples.size());
  int rate = 0;
  const std::vector<float> back = readWav(path, &rate);
  EXPECT_EQ(rate, 22050);
  ASSERT_EQ(back.size(), samples.size());
  for (size_t i = 0; i < samples.size(); ++i)
    EXPECT_NEAR(back[i], std::clamp(samples[i], -1.0f, 1.0f), 1.0 / 32767.0) << i;
  std::filesystem::remove(path);
}

TEST(Wav, AnUnwritablePathIsNamed) {
  const std::string path = "/no/such/dir/out.wav";
  try {
    writeWav(path, {0.0f}, 16000);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_THROW(readWav("/no/such.wav", nullptr), std::runtime_error);
}

}  // namespace
}  // namespace quietstep::experiments
