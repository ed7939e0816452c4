#pragma once
// Gait and impact-noise metrics of a run as pure functions of recorded signals (no MuJoCo).
//
// The impact-noise proxy follows docs/references.md [noise-proxy]: it is a simulation
// proxy, dB(rel) — no spectrum, no A-weighting, never dBA. Only differences between
// controllers on the same floor mean anything; the absolute levels here (re 1 W, re 1 J)
// exist so that a script can take those differences against a baseline run.
#include <deque>
#include <limits>
#include <utility>
#include <optional>
#include <vector>

#include "quietstep/common/statistics.h"
#include "quietstep/common/types.h"
#include "quietstep/robot/touchdown_monitor.h"

namespace quietstep::experiments::metrics {

// 10·log10(ratio); -inf for a zero ratio (no energy at all).
double decibels(double power_ratio);

// Streaming moments of a scalar signal sampled at a fixed rate.
class SignalStats {
 public:
  void add(double x);
  long count() const { return count_; }
  double mean() const;
  double rms() const;     // sqrt(mean(x²))
  double stddev() const;  // population standard deviation: the RMS of the detrended (mean-removed) signal
  double peakAbs() const { return peak_abs_; }
  // √2 · stddev: the amplitude of the sine that has the same detrended RMS.
  double oscillationAmplitude() const;

 private:
  long count_ = 0;
  double sum_ = 0.0, sum_sq_ = 0.0, peak_abs_ = 0.0;
};

// The largest mean of a signal over any `window` seconds (a moving average's maximum; 0 until the
// first full window). Samples come in time order.
class MovingAverageMax {
 public:
  explicit MovingAverageMax(double window) : window_(window) {}
  void add(double t, double x);
  double max() const { return best_; }

 private:
  double window_;
  std::deque<std::pair<double, double>> samples_;  // (t, x) within the last window
  double sum_ = 0.0, best_ = 0.0, first_ = -1.0;
};

// First-order Butterworth high-pass, H(s) = s / (s + ω_c), discretised by the bilinear
// transform with prewarping: y_k = b (x_k - x_{k-1}) + c y_{k-1}, K = tan(π f_c dt),
// b = 1 / (1 + K), c = (1 - K) / (1 + K). The gain is exactly 1/√2 at f_c, 0 at DC and 1 at
// the Nyquist frequency (a plain RC discretisation is ~10 % off at 40 Hz and 500 Hz). The
// first sample only sets the state (output 0), so a DC level causes no start-up transient.
class HighPassFilter {
 public:
  HighPassFilter(double cutoff_hz, double dt_s);
  double filter(double x);
  // Exact gain |H(e^{jωdt})| of this discrete filter at `frequency_hz`.
  double gainAt(double frequency_hz) const;

 private:
  double b_ = 0.0, c_ = 0.0, dt_ = 0.0, y_ = 0.0;
  std::optional<double> x_prev_;
};

// Σ_j mean((high-pass x_j)²) over the samples of a multi-channel signal (one high-pass per channel),
// and 10·log10 of it: the band power of, e.g., the joint torques above the gait's frequencies.
class HighPassPower {
 public:
  HighPassPower(int channels, double cutoff_hz, double dt_s);
  void add(const Eigen::VectorXd& x);
  double powerSum() const;  // Σ_j mean((high-pass x_j)²)
  double levelDb() const { return decibels(powerSum()); }

 private:
  std::vector<HighPassFilter> filters_;
  std::vector<double> sum_sq_;
  long count_ = 0;
};

// The motor-and-gear noise proxy (docs/references.md [motor-noise-proxy]): a simulation proxy in
// dB(rel), never dBA. Over the audible band that the control rate resolves (from cutoff_hz to the
// Nyquist frequency), re 1 (N·m)², summed over the joints:
//   winding  = mean (HP τ_j)²        the motor torque's ripple (current ripple in the windings)
//   gear     = mean (HP J_j q̈_j)²    the torque the gears pass to spin the rotor up and down
//                                    (J_j the rotor inertia at the joint, q̈_j by backward differences)
//   kd       = mean (HP k_d,j (q̇_des,j - q̇_j))²  the share of the motor torque from the damping gain
//   level    = 10·log10(winding + gear)
class MotorNoise {
 public:
  MotorNoise(const Vec12& rotor_inertia, double cutoff_hz, double dt_s);
  // One sample: the applied motor torques, the joint velocities and the damping term's torques.
  void add(const Vec12& motor_torque, const Vec12& joint_velocity, const Vec12& damping_torque);
  double windingPower() const { return winding_.powerSum(); }
  double gearPower() const { return gear_.powerSum(); }
  double dampingPower() const { return damping_.powerSum(); }
  double levelDb() const { return decibels(windingPower() + gearPower()); }

 private:
  Vec12 rotor_inertia_;
  double dt_;
  HighPassPower winding_, gear_, damping_;
  std::optional<Vec12> last_velocity_;
};

// Time derivative by backward differences of samples (t, x); nothing for the first sample.
class BackwardDifference {
 public:
  std::optional<double> add(double t_s, double x);

 private:
  std::optional<double> t_prev_, x_prev_;
};

// Impact energy of one touchdown, E = ½ m_eff (v_n² + α v_t²), J.
double impactEnergy(const robot::TouchdownEvent& e, double tangential_weight);

struct ImpactNoiseOptions {
  double tangential_weight = 0.0;   // α of the scuffing term (0–0.2)
  double reference_power_w = 1.0;   // P_ref: the baseline's Σ E_i / T
  double reference_energy_j = 1.0;  // E_ref: the baseline's max E_i
};

// The impact-noise proxy over a window of `window_s` (a simulation proxy, dB(rel)).
struct ImpactNoise {
  double power_w = 0.0;                                            // Σ E_i / T
  double level_db = -std::numeric_limits<double>::infinity();      // L_imp = 10·log10(power / P_ref)
  double level_abs_db = -std::numeric_limits<double>::infinity();  // 10·log10(power / 1 W)
  double peak_energy_j = 0.0;                                      // max E_i
  double peak_db = -std::numeric_limits<double>::infinity();       // L_peak = 10·log10(max E_i / E_ref)
  double peak_abs_db = -std::numeric_limits<double>::infinity();   // 10·log10(max E_i / 1 J)
};
ImpactNoise impactNoise(const std::vector<robot::TouchdownEvent>& events, double window_s,
                        const ImpactNoiseOptions& options = {});

// Normal touchdown speed over the events: mean and 95th percentile (nearest rank), m/s.
struct SpeedSummary {
  double mean_mps = 0.0;
  double p95_mps = 0.0;
};
SpeedSummary touchdownNormalSpeed(const std::vector<robot::TouchdownEvent>& events);

// Stepping of each leg from its consecutive touchdowns: the stride length is the horizontal
// distance between them (world frame), the step frequency 1 / the mean time between them
// (each foot's stepping rate, i.e. the gait-cycle frequency). Pooled over all legs. A foot that
// bounces off the ground and touches again within kSameStepWindow of its touchdown is still on the
// same step: the re-touch is an impact (the noise proxies count it) but not a stride.
constexpr double kSameStepWindow = 0.1;  // s, well under any gait's cycle (>= 0.4 s)
struct StrideSummary {
  int strides = 0;               // consecutive same-leg touchdown pairs
  double stride_length_m = 0.0;  // mean
  double step_frequency_hz = 0.0;
};
StrideSummary strideSummary(const std::vector<robot::TouchdownEvent>& events);

// Touchdowns on a side face (a stair riser, a block's side): the first contact's normal within 60°
// of horizontal (normal z < 0.5) -- a stubbed toe rather than a step onto a tread.
int sideTouchdowns(const std::vector<robot::TouchdownEvent>& events);

// Contact force rate, L_F = 10·log10(mean over touchdown windows of (dF_n/dt)²) re 1 (N/s)²;
// -inf for no events. Depends strongly on solref and the time step: compare at fixed ones.
double forceRateDb(const std::vector<robot::TouchdownEvent>& events);

// The trunk's tilt from level: the angle between its z axis and the world's, rad (yaw excluded).
double tiltAngle(const Mat3& rotation_world_body);

}  // namespace quietstep::experiments::metrics
