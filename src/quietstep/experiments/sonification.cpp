#include "quietstep/experiments/sonification.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "quietstep/common/atomic_file.h"

namespace quietstep::experiments {

namespace {

constexpr double kPi = 3.14159265358979323846;
// The knock: two partials and their decay (a foot on a hard floor: a short, bright sound).
constexpr double kKnockLowHz = 700.0, kKnockHighHz = 1900.0;
constexpr double kKnockDecayS = 0.012;
constexpr double kKnockLengthS = 6.0 * kKnockDecayS;  // then below -50 dB

double knock(double t) {
  if (t < 0.0 || t > kKnockLengthS) return 0.0;
  return std::exp(-t / kKnockDecayS) *
         (0.6 * std::sin(2.0 * kPi * kKnockLowHz * t) + 0.4 * std::sin(2.0 * kPi * kKnockHighHz * t + 0.5));
}

// The motor track at time t, linearly interpolated between its control ticks (0 outside them).
double motorAt(const MotorSoundTrack& motors, double t) {
  const std::vector<double>& s = motors.samples();
  const double position = t / motors.dt();
  if (s.empty() || position < 0.0 || position > static_cast<double>(s.size() - 1)) return 0.0;
  const size_t k = static_cast<size_t>(position);
  if (k + 1 >= s.size()) return s.back();
  const double w = position - static_cast<double>(k);
  return (1.0 - w) * s[k] + w * s[k + 1];
}

void putLittleEndian(std::ofstream& out, std::uint32_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.put(static_cast<char>((value >> (8 * i)) & 0xFF));
}

std::uint32_t getLittleEndian(const std::string& data, size_t at, int bytes) {
  std::uint32_t value = 0;
  for (int i = bytes - 1; i >= 0; --i) value = (value << 8) | static_cast<unsigned char>(data[at + i]);
  return value;
}

}  // namespace

MotorSoundTrack::MotorSoundTrack(double dt_s, double cutoff_hz)
    : dt_(dt_s), filters_(kNumJoints, metrics::HighPassFilter(cutoff_hz, dt_s)) {}

void MotorSoundTrack::add(const Vec12& motor_torque) {
  double sum = 0.0;
  for (int j = 0; j < kNumJoints; ++j) sum += filters_[static_cast<size_t>(j)].filter(motor_torque[j]);
  samples_.push_back(sum);
}

std::vector<float> sonify(const std::vector<robot::TouchdownEvent>& touchdowns, const MotorSoundTrack& motors,
                          double start_s, double end_s, const SonificationSettings& settings) {
  if (settings.sample_rate <= 0) throw std::invalid_argument("sonification: the sample rate must be > 0");
  if (!(end_s > start_s)) throw std::invalid_argument("sonification: the end must come after the start");
  const double rate = settings.sample_rate;
  std::vector<double> mix(static_cast<size_t>(std::ceil((end_s - start_s) * rate)), 0.0);
  const auto timeOf = [&](long i) { return start_s + static_cast<double>(i) / rate; };
  for (size_t i = 0; i < mix.size(); ++i) mix[i] = settings.motor_gain * motorAt(motors, timeOf(static_cast<long>(i)));
  for (const robot::TouchdownEvent& e : touchdowns) {
    const double energy = 0.5 * e.effective_mass_kg * e.normal_speed_mps * e.normal_speed_mps;
    const double amplitude = settings.knock_gain * std::sqrt(std::max(energy, 0.0));
    const long first = std::max<long>(0, std::lround(std::ceil((e.time_s - start_s) * rate)));
    const long last =
        std::min<long>(static_cast<long>(mix.size()) - 1, std::lround((e.time_s + kKnockLengthS - start_s) * rate));
    for (long i = first; i <= last; ++i) mix[static_cast<size_t>(i)] += amplitude * knock(timeOf(i) - e.time_s);
  }
  std::vector<float> out(mix.size());
  for (size_t i = 0; i < mix.size(); ++i) out[i] = static_cast<float>(std::clamp(mix[i], -1.0, 1.0));
  return out;
}

std::vector<float> concatenate(const std::vector<float>& first, double gap_s, const std::vector<float>& second,
                               int sample_rate) {
  std::vector<float> out = first;
  out.resize(first.size() + static_cast<size_t>(std::lround(std::max(gap_s, 0.0) * sample_rate)), 0.0f);
  out.insert(out.end(), second.begin(), second.end());
  return out;
}

void writeWav(const std::string& path, const std::vector<float>& samples, int sample_rate) {
  if (sample_rate <= 0) throw std::invalid_argument("writeWav: the sample rate must be > 0");
  AtomicFile file(path, "the audio file", std::ios::binary);
  std::ofstream& out = file.stream();
  const std::uint32_t data_bytes = static_cast<std::uint32_t>(2 * samples.size());
  out.write("RIFF", 4);
  putLittleEndian(out, 36 + data_bytes, 4);
  out.write("WAVEfmt ", 8);
  putLittleEndian(out, 16, 4);  // PCM format chunk size
  putLittleEndian(out, 1, 2);   // PCM
  putLittleEndian(out, 1, 2);   // mono
  putLittleEndian(out, static_cast<std::uint32_t>(sample_rate), 4);
  putLittleEndian(out, static_cast<std::uint32_t>(2 * sample_rate), 4);  // bytes per second
  putLittleEndian(out, 2, 2);                                            // bytes per frame
  putLittleEndian(out, 16, 2);                                           // bits per sample
  out.write("data", 4);
  putLittleEndian(out, data_bytes, 4);
  for (float s : samples) {
    const long v = std::lround(std::clamp(static_cast<double>(s), -1.0, 1.0) * 32767.0);
    putLittleEndian(out, static_cast<std::uint32_t>(static_cast<std::int16_t>(v)) & 0xFFFF, 2);
  }
  file.commit();
}

std::vector<float> readWav(const std::string& path, int* sample_rate) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the audio file " + path);
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (data.size() < 44 || data.compare(0, 4, "RIFF") != 0 || data.compare(8, 8, "WAVEfmt ") != 0 ||
      getLittleEndian(data, 20, 2) != 1 || getLittleEndian(data, 22, 2) != 1 || getLittleEndian(data, 34, 2) != 16 ||
      data.compare(36, 4, "data") != 0)
    throw std::runtime_error("the audio file " + path + " is not a 16-bit PCM mono WAV as writeWav writes");
  const std::uint32_t bytes = getLittleEndian(data, 40, 4);
  if (data.size() < 44 + static_cast<size_t>(bytes))
    throw std::runtime_error("the audio file " + path + " is cut short");
  if (sample_rate) *sample_rate = static_cast<int>(getLittleEndian(data, 24, 4));
  std::vector<float> samples(bytes / 2);
  for (size_t i = 0; i < samples.size(); ++i)
    samples[i] = static_cast<std::int16_t>(getLittleEndian(data, 44 + 2 * i, 2)) / 32767.0f;
  return samples;
}

}  // namespace quietstep::experiments
