// RunMetrics end to end on a synthetic run with known answers: the gait and impact fields of
// the summary (walking phase, steady window, touchdowns before the walk ignored) and their JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "quietstep/experiments/run_metrics.h"

namespace quietstep::experiments {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 0.002;                        // s, control period
constexpr double kWalkStart = 2.0;                   // s, simulation time
constexpr double kSteadyStart = 1.0;                 // s of walking phase
constexpr int kWalkTicks = 5000;                     // 10 s
constexpr double kSpeed = 0.5, kSpeedWobble = 0.05;  // m/s: vx = 0.5 + 0.05 sin(2π 2 t)
constexpr double kRollRate = 0.3;                    // rad/s amplitude at 1.5 Hz
constexpr double kTilt = 0.05;                       // rad, constant roll
constexpr double kHeave = 0.004;                     // m amplitude of a 3 Hz vertical bob
const double kHeaveOmega = 2.0 * kPi * 3.0;

std::string jsonLine(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\"");
  if (at == std::string::npos) return "";
  return json.substr(at, json.find('\n', at) - at);
}

class SyntheticRun : public ::testing::Test {
 protected:
  void tick(int k) {
    const double phase = k * kDt;
    robot::GroundTruth truth;
    truth.time = kWalkStart + phase + kDt;  // after the tick's physics
    truth.state.orientation = Quat(Eigen::AngleAxisd(kTilt, Vec3::UnitX()));
    const double vx = kSpeed + kSpeedWobble * std::sin(2.0 * kPi * 2.0 * phase);
    // World velocity whose body-frame x is vx (the tilt is about x).
    truth.state.velocity_world = truth.state.rotation() * Vec3(vx, 0.0, 0.0);
    truth.state.velocity_world.z() = kHeave * kHeaveOmega * std::cos(kHeaveOmega * truth.time);
    truth.state.omega_body = Vec3(kRollRate * std::sin(2.0 * kPi * 1.5 * phase), 0.0, 0.0);
    truth.state.position_world = Vec3(phase * kSpeed, 0.0, 0.3);
    SensorData sensors;
    sensors.time = kWalkStart + phase;
    sensors.tau_est = Vec12::Constant(4.0);
    control::TickInfo info;
    info.command.vx = kSpeed;
    const LowCommand command;
    const sim::TickSample s{sensors.time, phase, &truth, &truth, &sensors, nullptr, &info, &command};
    metrics.add(s);
  }
  // A trot with a 0.5 s cycle: every foot touches down every 0.5 s, 0.2 m further on.
  static std::vector<robot::TouchdownEvent> trot(double first_time, int cycles) {
    std::vector<robot::TouchdownEvent> events;
    for (int c = 0; c < cycles; ++c) {
      for (int leg = 0; leg < kNumLegs; ++leg) {
        robot::TouchdownEvent e;
        e.leg = leg;
        e.time_s = first_time + 0.5 * c + (leg == 1 || leg == 2 ? 0.25 : 0.0);
        e.foot_position_world = Vec3(0.4 * e.time_s, leg % 2 ? 0.13 : -0.13, 0.02);
        e.effective_mass_kg = 0.5;
        e.normal_speed_mps = 0.4;
        e.mean_square_force_rate = 1e10;
        events.push_back(e);
      }
    }
    return events;
  }
  RunMetrics metrics{kSteadyStart, 0.3};
};

TEST_F(SyntheticRun, GaitAndImpactFieldsHaveTheirKnownValues) {
  for (int k = -500; k < kWalkTicks; ++k) tick(k);
  // 20 cycles during the walk, and touchdowns of the stand-up before it (ignored).
  std::vector<robot::TouchdownEvent> events = trot(0.3, 3);
  for (const auto& e : trot(kWalkStart + 0.1, 20)) events.push_back(e);
  metrics.addTouchdowns(events, kWalkStart);
  RunSummary r;
  metrics.finish(r);

  const double window = (kWalkTicks - 1) * kDt;
  EXPECT_NEAR(r.duration_s, window, 1e-12);
  EXPECT_EQ(r.touchdowns, 80.0);
  EXPECT_NEAR(r.touchdown_rate_hz, 80.0 / window, 1e-9);
  EXPECT_NEAR(r.touchdown_speed_mean_mps, 0.4, 1e-12);
  EXPECT_NEAR(r.touchdown_speed_p95_mps, 0.4, 1e-12);
  EXPECT_NEAR(r.touchdown_effective_mass_mean_kg, 0.5, 1e-12);
  EXPECT_NEAR(r.impact_noise_proxy_db, 10.0 * std::log10(80.0 * 0.04 / window), 1e-9);
  EXPECT_NEAR(r.impact_peak_db, 10.0 * std::log10(0.04), 1e-9);
  EXPECT_NEAR(r.stride_length_m, 0.2, 1e-9);
  EXPECT_NEAR(r.step_frequency_hz, 2.0, 1e-9);
  EXPECT_NEAR(r.force_rate_db, 100.0, 1e-9);
  // The steady window (1 s to 10 s) holds 18 whole periods of the 2 Hz wobble.
  EXPECT_NEAR(r.forward_velocity_rms_error_mps, kSpeedWobble / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(r.forward_velocity_oscillation_mps, kSpeedWobble, 1e-9);
  EXPECT_NEAR(r.rms_roll_rate_radps, kRollRate / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(r.peak_roll_rate_radps, kRollRate, 1e-3 * kRollRate);
  EXPECT_EQ(r.peak_pitch_rate_radps, 0.0);
  EXPECT_NEAR(r.orientation_error_rms_rad, kTilt, 1e-12);
  const double accel_rms = kHeave * kHeaveOmega * kHeaveOmega / std::sqrt(2.0);
  EXPECT_NEAR(r.vertical_accel_rms_mps2, accel_rms, 5e-3 * accel_rms);
  EXPECT_TRUE(std::isinf(r.motor_noise_proxy_db)) << "constant torque, still joints: no motor noise";
  EXPECT_TRUE(std::isinf(r.motor_damping_db));

  const std::string json = r.toJson();
  EXPECT_EQ(jsonLine(json, "motor_noise_proxy_db"), "\"motor_noise_proxy_db\": null,");
  EXPECT_EQ(jsonLine(json, "touchdowns"), "\"touchdowns\": 80,");
  EXPECT_EQ(jsonLine(json, "step_frequency_hz"), "\"step_frequency_hz\": 2,");
  for (const char* key :
       {"touchdown_speed_mean_mps", "touchdown_speed_p95_mps", "impact_noise_proxy_db", "impact_peak_db",
        "stride_length_m", "forward_velocity_rms_error_mps", "forward_velocity_oscillation_mps", "peak_roll_rate_radps",
        "peak_pitch_rate_radps", "orientation_error_rms_rad", "force_rate_db", "vertical_accel_rms_mps2"})
    EXPECT_FALSE(jsonLine(json, key).empty()) << key;
}

TEST_F(SyntheticRun, NoTouchdownsGiveNullLevels) {
  for (int k = 0; k < 100; ++k) tick(k);
  RunSummary r;
  metrics.finish(r);
  EXPECT_EQ(r.touchdowns, 0.0);
  EXPECT_EQ(r.stride_length_m, 0.0);
  const std::string json = r.toJson();
  EXPECT_EQ(jsonLine(json, "impact_noise_proxy_db"), "\"impact_noise_proxy_db\": null,");
  EXPECT_EQ(jsonLine(json, "impact_peak_db"), "\"impact_peak_db\": null,");
  EXPECT_EQ(jsonLine(json, "force_rate_db"), "\"force_rate_db\": null,");
}

}  // namespace
}  // namespace quietstep::experiments
