// Tests of the gait and impact-noise metrics on synthetic signals with known answers:
// sine amplitudes and RMS, a high-pass on DC + sine, exact impact energies for the noise
// proxy (a simulation proxy, dB(rel)), constant-rate stepping for stride and frequency.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "quietstep/experiments/gait_metrics.h"

namespace quietstep::experiments::metrics {
namespace {

constexpr double kPi = 3.14159265358979323846;

robot::TouchdownEvent impact(double mass_kg, double normal_mps, double tangential_mps = 0.0) {
  robot::TouchdownEvent e;
  e.effective_mass_kg = mass_kg;
  e.normal_speed_mps = normal_mps;
  e.tangential_speed_mps = tangential_mps;
  return e;
}

// ---- Basics ----

TEST(GaitMetricsBasics, Decibels) {
  EXPECT_NEAR(decibels(100.0), 20.0, 1e-12);
  EXPECT_NEAR(decibels(0.5), -3.0103, 1e-4);
  EXPECT_TRUE(std::isinf(decibels(0.0)) && decibels(0.0) < 0.0);
}

// ---- Signals ----

TEST(SignalStats, SineOverWholePeriodsHasItsAmplitudeAndRms) {
  // v = 0.5 + 0.05 sin(2π 2 t) at 500 Hz over 10 s: 20 whole periods.
  const double offset = 0.5, amplitude = 0.05, dt = 0.002;
  SignalStats v, error;
  for (int k = 0; k < 5000; ++k) {
    const double x = offset + amplitude * std::sin(2.0 * kPi * 2.0 * k * dt);
    v.add(x);
    error.add(x - offset);  // against a command equal to the mean
  }
  EXPECT_EQ(v.count(), 5000);
  EXPECT_NEAR(v.mean(), offset, 1e-12);
  EXPECT_NEAR(v.stddev(), amplitude / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(v.oscillationAmplitude(), amplitude, 1e-9);
  EXPECT_NEAR(error.rms(), amplitude / std::sqrt(2.0), 1e-12);
  // The crest falls between samples: within 1e-4 of the amplitude at 250 samples a period.
  EXPECT_NEAR(v.peakAbs(), offset + amplitude, 1e-4 * amplitude);
  EXPECT_NEAR(error.peakAbs(), amplitude, 1e-4 * amplitude);
}

TEST(SignalStats, EmptyIsZero) {
  const SignalStats s;
  EXPECT_EQ(s.rms(), 0.0);
  EXPECT_EQ(s.stddev(), 0.0);
  EXPECT_EQ(s.mean(), 0.0);
}

TEST(HighPassFilter, GainIsHalfPowerAtTheCutoffAndZeroAtDc) {
  const HighPassFilter hp(40.0, 0.002);
  EXPECT_NEAR(hp.gainAt(40.0), 1.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(hp.gainAt(0.0), 0.0, 1e-12);
  EXPECT_NEAR(hp.gainAt(250.0), 1.0, 1e-12);  // Nyquist
  EXPECT_LT(hp.gainAt(2.0), 0.06);            // gait frequencies are removed
}

TEST(HighPassFilter, RemovesDcAndPassesASineWithItsGain) {
  const double dt = 0.002, f = 100.0, amplitude = 0.3;
  HighPassFilter dc_only(40.0, dt), dc_and_sine(40.0, dt);
  double dc_max = 0.0, sum_sq = 0.0;
  int n = 0;
  for (int k = 0; k < 5000; ++k) {
    const double t = k * dt;
    dc_max = std::max(dc_max, std::abs(dc_only.filter(7.0)));
    const double y = dc_and_sine.filter(7.0 + amplitude * std::sin(2.0 * kPi * f * t));
    if (t >= 1.0) {  // after the start-up transient (time constant ~4 ms)
      sum_sq += y * y;
      ++n;
    }
  }
  EXPECT_EQ(dc_max, 0.0);
  const double gain = dc_and_sine.gainAt(f);
  EXPECT_NEAR(sum_sq / n, gain * gain * amplitude * amplitude / 2.0, 1e-3 * amplitude * amplitude);
}

TEST(HighPassFilter, RejectsACutoffAboveNyquist) {
  EXPECT_THROW(HighPassFilter(300.0, 0.002), std::invalid_argument);
  EXPECT_THROW(HighPassFilter(0.0, 0.002), std::invalid_argument);
}

TEST(HighPassPower, SumsTheHighPassPowerOfEveryChannel) {
  const double dt = 0.002, f = 100.0, a0 = 0.2, a1 = 0.4;
  HighPassPower ripple(3, 40.0, dt);
  for (int k = 0; k < 50000; ++k) {
    const double s = std::sin(2.0 * kPi * f * k * dt);
    ripple.add(Eigen::Vector3d(5.0 + a0 * s, -3.0 + a1 * s, 12.0));  // joint 2: constant
  }
  const double gain = HighPassFilter(40.0, dt).gainAt(f);
  const double expected = gain * gain * (a0 * a0 + a1 * a1) / 2.0;
  EXPECT_NEAR(ripple.powerSum(), expected, 2e-3 * expected);
  EXPECT_NEAR(ripple.levelDb(), 10.0 * std::log10(expected), 0.01);
  EXPECT_THROW(ripple.add(Eigen::Vector2d::Zero()), std::invalid_argument);
}

TEST(HighPassPower, ConstantSignalsHaveNoPower) {
  HighPassPower ripple(2, 40.0, 0.002);
  for (int k = 0; k < 100; ++k) ripple.add(Eigen::Vector2d(3.0, -1.0));
  EXPECT_EQ(ripple.powerSum(), 0.0);
  EXPECT_TRUE(std::isinf(ripple.levelDb()));
}

// A joint swinging as q = A sin(ω t): the rotor's inertial torque J q̈ = -J A ω² sin(ω t) (the
// backward difference of q̇ lags half a sample and scales the amplitude by sinc), the motor torque
// a sine of its own, and the damping term k_d (0 - q̇) = -k_d A ω cos(ω t).
TEST(MotorNoise, EachTermIsTheHighPassPowerOfItsTorque) {
  const double dt = 0.002, f = 60.0, w = 2.0 * kPi * f, amplitude = 0.01, tau_amplitude = 0.5, kd = 2.0;
  Vec12 inertia = Vec12::Zero();
  inertia[4] = 0.0045;
  MotorNoise noise(inertia, 20.0, dt);
  for (int k = 0; k < 50000; ++k) {
    const double t = k * dt;
    Vec12 tau = Vec12::Constant(3.0), qd = Vec12::Zero(), damping = Vec12::Zero();
    tau[4] += tau_amplitude * std::sin(w * t);
    qd[4] = amplitude * w * std::cos(w * t);
    damping[4] = -kd * qd[4];
    noise.add(tau, qd, damping);
  }
  const double g = HighPassFilter(20.0, dt).gainAt(f);
  const double winding = g * g * tau_amplitude * tau_amplitude / 2.0;
  // (q̇_k - q̇_{k-1}) / dt of a cosine: amplitude A ω · 2 sin(ω dt / 2) / dt.
  const double accel_amplitude = amplitude * w * 2.0 * std::sin(w * dt / 2.0) / dt;
  const double gear = g * g * std::pow(0.0045 * accel_amplitude, 2) / 2.0;
  const double damping = g * g * std::pow(kd * amplitude * w, 2) / 2.0;
  EXPECT_NEAR(noise.windingPower(), winding, 2e-3 * winding);
  EXPECT_NEAR(noise.gearPower(), gear, 2e-3 * gear);
  EXPECT_NEAR(noise.dampingPower(), damping, 2e-3 * damping);
  EXPECT_NEAR(noise.levelDb(), 10.0 * std::log10(winding + gear), 0.01);
}

TEST(MotorNoise, FourTimesTheDampingGainIsTwelveDecibelsMoreDampingNoise) {
  const double dt = 0.002;
  MotorNoise soft(Vec12::Constant(0.0045), 20.0, dt), stiff(Vec12::Constant(0.0045), 20.0, dt);
  for (int k = 0; k < 20000; ++k) {
    const double v = std::sin(2.0 * kPi * 80.0 * k * dt) + 0.3 * std::sin(2.0 * kPi * 130.0 * k * dt);
    const Vec12 qd = Vec12::Constant(v);
    soft.add(Vec12::Zero(), qd, -0.5 * qd);
    stiff.add(Vec12::Zero(), qd, -2.0 * qd);
  }
  EXPECT_NEAR(10.0 * std::log10(stiff.dampingPower() / soft.dampingPower()), 20.0 * std::log10(4.0), 1e-9);
  EXPECT_EQ(soft.windingPower(), 0.0);
  EXPECT_NEAR(soft.gearPower(), stiff.gearPower(), 1e-15);
}

TEST(MotorNoise, RejectsNegativeRotorInertia) {
  Vec12 inertia = Vec12::Zero();
  inertia[0] = -1.0;
  EXPECT_THROW(MotorNoise(inertia, 20.0, 0.002), std::invalid_argument);
}

TEST(BackwardDifference, RampHasItsSlopeAndASineItsDerivativeRms) {
  BackwardDifference ramp;
  EXPECT_FALSE(ramp.add(0.0, 2.0).has_value());
  ASSERT_TRUE(ramp.add(0.002, 2.001).has_value());
  EXPECT_NEAR(*ramp.add(0.004, 2.002), 0.5, 1e-9);
  // Vertical velocity A ω cos(ω t): the acceleration -A ω² sin(ω t) has RMS A ω² / √2.
  const double amplitude = 0.01, omega = 2.0 * kPi * 3.5, dt = 0.0005;
  BackwardDifference velocity;
  SignalStats accel;
  for (int k = 0; k < 40000; ++k) {
    const double t = k * dt;
    if (auto a = velocity.add(t, amplitude * omega * std::cos(omega * t))) accel.add(*a);
  }
  const double expected = amplitude * omega * omega / std::sqrt(2.0);
  EXPECT_NEAR(accel.rms(), expected, 2e-3 * expected);
}

TEST(TiltAngle, IsRollPitchAndIgnoresYaw) {
  const Mat3 yaw = Eigen::AngleAxisd(1.0, Vec3::UnitZ()).toRotationMatrix();
  const Mat3 roll = Eigen::AngleAxisd(0.1, Vec3::UnitX()).toRotationMatrix();
  const Mat3 pitch = Eigen::AngleAxisd(-0.2, Vec3::UnitY()).toRotationMatrix();
  EXPECT_NEAR(tiltAngle(Mat3::Identity()), 0.0, 1e-15);
  EXPECT_NEAR(tiltAngle(yaw), 0.0, 1e-15);
  EXPECT_NEAR(tiltAngle(yaw * roll), 0.1, 1e-12);
  EXPECT_NEAR(tiltAngle(yaw * pitch), 0.2, 1e-12);
  EXPECT_NEAR(tiltAngle(Eigen::AngleAxisd(1e-7, Vec3::UnitX()).toRotationMatrix()), 1e-7, 1e-15);
}

// ---- Impact-noise proxy (a simulation proxy, dB(rel)) ----

TEST(ImpactNoise, KnownImpulseEnergiesGiveTheExactLevel) {
  // 10 touchdowns of 0.5 kg at 0.4 m/s in 2 s: E = 0.04 J each, 0.2 W.
  std::vector<robot::TouchdownEvent> events(10, impact(0.5, 0.4, 0.3));
  EXPECT_NEAR(impactEnergy(events[0], 0.0), 0.04, 1e-15);
  EXPECT_NEAR(impactEnergy(events[0], 0.2), 0.5 * 0.5 * (0.16 + 0.2 * 0.09), 1e-15);
  ImpactNoiseOptions options;
  options.reference_power_w = 0.1;
  options.reference_energy_j = 0.04;
  const ImpactNoise n = impactNoise(events, 2.0, options);
  EXPECT_NEAR(n.power_w, 0.2, 1e-15);
  EXPECT_NEAR(n.level_abs_db, 10.0 * std::log10(0.2), 1e-12);
  EXPECT_NEAR(n.level_db, 10.0 * std::log10(2.0), 1e-12);
  EXPECT_NEAR(n.peak_energy_j, 0.04, 1e-15);
  EXPECT_NEAR(n.peak_abs_db, 10.0 * std::log10(0.04), 1e-12);
  EXPECT_NEAR(n.peak_db, 0.0, 1e-12);
}

TEST(ImpactNoise, SensitivitiesOfTheReference) {
  const std::vector<robot::TouchdownEvent> base(8, impact(0.6, 0.5));
  const double l0 = impactNoise(base, 4.0).level_abs_db;
  // Halving v_n: -6 dB. Halving m_eff or the step rate: -3 dB.
  EXPECT_NEAR(impactNoise(std::vector<robot::TouchdownEvent>(8, impact(0.6, 0.25)), 4.0).level_abs_db - l0,
              -20.0 * std::log10(2.0), 1e-9);
  EXPECT_NEAR(impactNoise(std::vector<robot::TouchdownEvent>(8, impact(0.3, 0.5)), 4.0).level_abs_db - l0,
              -10.0 * std::log10(2.0), 1e-9);
  EXPECT_NEAR(impactNoise(std::vector<robot::TouchdownEvent>(4, impact(0.6, 0.5)), 4.0).level_abs_db - l0,
              -10.0 * std::log10(2.0), 1e-9);
}

TEST(ImpactNoise, PeakIsTheLargestImpact) {
  std::vector<robot::TouchdownEvent> events = {impact(0.5, 0.2), impact(0.5, 0.8), impact(0.5, 0.4)};
  const ImpactNoise n = impactNoise(events, 1.0);
  EXPECT_NEAR(n.peak_energy_j, 0.16, 1e-15);
  EXPECT_NEAR(n.power_w, 0.01 + 0.16 + 0.04, 1e-15);
}

TEST(ImpactNoise, NoTouchdownsIsMinusInfinity) {
  const ImpactNoise n = impactNoise({}, 10.0);
  EXPECT_EQ(n.power_w, 0.0);
  EXPECT_TRUE(std::isinf(n.level_abs_db) && n.level_abs_db < 0.0);
  EXPECT_TRUE(std::isinf(n.peak_abs_db));
}

TEST(TouchdownSpeed, MeanAndP95) {
  std::vector<robot::TouchdownEvent> events;
  for (int i = 1; i <= 100; ++i) events.push_back(impact(0.5, 0.01 * i));
  const SpeedSummary s = touchdownNormalSpeed(events);
  EXPECT_NEAR(s.mean_mps, 0.505, 1e-12);
  EXPECT_NEAR(s.p95_mps, 0.95, 1e-12);
  EXPECT_EQ(touchdownNormalSpeed({}).mean_mps, 0.0);
}

TEST(ForceRate, IsTheMeanSquareOverTouchdownWindowsInDb) {
  std::vector<robot::TouchdownEvent> events(2);
  events[0].mean_square_force_rate = 1e10;
  events[1].mean_square_force_rate = 3e10;
  EXPECT_NEAR(forceRateDb(events), 10.0 * std::log10(2e10), 1e-9);
  EXPECT_TRUE(std::isinf(forceRateDb({})));
}

TEST(SideTouchdowns, CountsFirstContactsWithinSixtyDegreesOfHorizontal) {
  std::vector<robot::TouchdownEvent> events(5);
  events[0].normal_world = Vec3::UnitZ();                                   // a tread
  events[1].normal_world = -Vec3::UnitX();                                  // a riser, foot in front of it
  events[2].normal_world = Vec3(std::sin(1.0), 0.0, std::cos(1.0));         // 57° from vertical: an edge, top
  events[3].normal_world = Vec3(std::sin(1.1), 0.0, std::cos(1.1));         // 63°: an edge, from the side
  events[4].normal_world = Vec3(0.0, std::sin(1.3), std::cos(1.3));         // a block's side
  EXPECT_EQ(sideTouchdowns(events), 3);
  EXPECT_EQ(sideTouchdowns({}), 0);
}

// ---- Stepping ----

TEST(StrideSummary, ConstantRateTrotHasItsStrideAndFrequency) {
  // A trot at 0.4 m/s with a 0.5 s cycle: each foot touches down every 0.5 s, 0.2 m further on.
  const double speed = 0.4, period = 0.5;
  const double offsets[4] = {0.0, 0.25, 0.25, 0.0};
  const Vec3 start[4] = {Vec3(0.19, -0.13, 0.02), Vec3(0.19, 0.13, 0.02), Vec3(-0.19, -0.13, 0.02),
                         Vec3(-0.19, 0.13, 0.02)};
  std::vector<robot::TouchdownEvent> events;
  for (int k = 9; k >= 0; --k) {  // newest first: the order of the list must not matter
    for (int leg = 0; leg < 4; ++leg) {
      robot::TouchdownEvent e;
      e.leg = leg;
      e.time_s = 3.0 + offsets[leg] + k * period;
      e.foot_position_world = start[leg] + Vec3(speed * e.time_s, 0.0, 0.0);
      events.push_back(e);
    }
  }
  const StrideSummary s = strideSummary(events);
  EXPECT_EQ(s.strides, 4 * 9);
  EXPECT_NEAR(s.stride_length_m, speed * period, 1e-12);
  EXPECT_NEAR(s.step_frequency_hz, 1.0 / period, 1e-12);
}

TEST(StrideSummary, ABounceIsNotAStride) {
  // One foot steps every 0.5 s, 0.2 m further on; after every touchdown it bounces and touches
  // again 35 ms later, 1 mm on. The strides are the steps', not the bounces'.
  std::vector<robot::TouchdownEvent> events;
  for (int k = 0; k < 6; ++k) {
    for (double bounce : {0.0, 0.035}) {
      robot::TouchdownEvent e;
      e.time_s = 1.0 + 0.5 * k + bounce;
      e.foot_position_world = Vec3(0.2 * k + (bounce > 0.0 ? 0.001 : 0.0), 0.0, 0.02);
      events.push_back(e);
    }
  }
  const StrideSummary s = strideSummary(events);
  EXPECT_EQ(s.strides, 5);
  EXPECT_NEAR(s.stride_length_m, 0.2, 1e-12);
  EXPECT_NEAR(s.step_frequency_hz, 2.0, 1e-12);
}

TEST(StrideSummary, OneTouchdownPerLegHasNoStride) {
  std::vector<robot::TouchdownEvent> events(4);
  for (int leg = 0; leg < 4; ++leg) events[leg].leg = leg;
  const StrideSummary s = strideSummary(events);
  EXPECT_EQ(s.strides, 0);
  EXPECT_EQ(s.stride_length_m, 0.0);
  EXPECT_EQ(s.step_frequency_hz, 0.0);
}

}  // namespace
}  // namespace quietstep::experiments::metrics
