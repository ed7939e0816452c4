#pragma once
// A sonification of a simulated run: sound made up from the run's two noise proxies so that two
// profiles can be compared by ear. It is not a recording and not a prediction of what a microphone
// would measure: every file and message says "sonification of the simulation".
//
// - Touchdowns (robot/touchdown_monitor.h): each one a short knock, a decaying pair of partials
//   (700 and 1900 Hz, time constant 12 ms) whose amplitude is knock_gain * sqrt(E_i / 1 J), with
//   E_i = m_eff v_n^2 / 2 the impact proxy's energy (sound pressure goes with the square root of
//   the radiated energy, so halving the touchdown speed halves the knock, -6 dB, as in the proxy).
// - Motors (experiments/gait_metrics.h MotorNoise): the sum over the joints of the high-passed
//   motor torques (20 Hz up, at the control rate), the proxy's own signal, already in the audible
//   band: played as it is, times motor_gain per N m, linearly interpolated to the audio rate.
// The gains are fixed (never normalised per file), so two files of the same settings compare.
#include <string>
#include <vector>

#include "quietstep/common/types.h"
#include "quietstep/experiments/gait_metrics.h"
#include "quietstep/robot/touchdown_monitor.h"

namespace quietstep::experiments {

struct SonificationSettings {
  int sample_rate = 16000;   // Hz
  double knock_gain = 1.25;  // amplitude per sqrt(J) of touchdown energy
  double motor_gain = 0.01;  // amplitude per N m of summed high-passed motor torque
};

// The motors' part of the sound: one sample per control tick of sum_j HP tau_j.
class MotorSoundTrack {
 public:
  // dt_s: the control period; cutoff_hz: the high-pass (the motor proxy's 20 Hz).
  MotorSoundTrack(double dt_s, double cutoff_hz = 20.0);
  void add(const Vec12& motor_torque);
  const std::vector<double>& samples() const { return samples_; }
  double dt() const { return dt_; }

 private:
  double dt_;
  std::vector<metrics::HighPassFilter> filters_;  // one per joint
  std::vector<double> samples_;
};

// Mono audio over [start_s, end_s] of simulation time, samples clamped to [-1, 1]. The motor track
// starts at time 0. Throws std::invalid_argument on a non-positive sample rate or end_s <= start_s.
std::vector<float> sonify(const std::vector<robot::TouchdownEvent>& touchdowns, const MotorSoundTrack& motors,
                          double start_s, double end_s, const SonificationSettings& settings = {});

// `first`, gap_s of silence, then `second` (an A/B comparison in one file).
std::vector<float> concatenate(const std::vector<float>& first, double gap_s, const std::vector<float>& second,
                               int sample_rate);

// 16-bit PCM mono WAV, written to `path` + ".tmp" and renamed. Throws std::runtime_error naming the
// path when it cannot be written.
void writeWav(const std::string& path, const std::vector<float>& samples, int sample_rate);

// Reads a file written by writeWav (for tests and tools): the samples scaled to [-1, 1] and the rate.
// Throws std::runtime_error naming the path on anything else.
std::vector<float> readWav(const std::string& path, int* sample_rate);

}  // namespace quietstep::experiments
