// LinearKalmanFilter::update() in steady state (a trot stance with 2 feet trusted and a
// stand with 4; no feet trusted for the IMU-only path), and one leg forward-kinematics
// call. Run with --benchmark_repetitions=N to get the median; the registered benchmarks
// already repeat 10 times and print mean / median / stddev.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <string>

#include "quietstep/common/paths.h"
#include "quietstep/estimation/linear_kalman_filter.h"
#include "quietstep/model/leg_kinematics.h"
#include "quietstep/model/robot_model.h"

namespace {

using namespace quietstep;
using namespace quietstep::estimation;

constexpr double kDt = 0.002;
constexpr int kSamples = 64;  // distinct samples, so the benchmark does not replay one input

std::string go1Path() { return projectPath("models/go1/go1.xml"); }

model::RobotModel& go1Model() {
  static model::RobotModel model(go1Path());
  return model;
}

// A gently swaying stand: small joint and IMU motions; `loaded` feet carry 60 N.
std::array<SensorData, kSamples> swayingSamples(const std::array<bool, kNumLegs>& loaded) {
  std::array<SensorData, kSamples> samples;
  for (int k = 0; k < kSamples; ++k) {
    const double phase = 2.0 * M_PI * k / kSamples;
    SensorData& s = samples[k];
    s.imu_orientation = Quat(Eigen::AngleAxisd(0.02 * std::sin(phase), Vec3::UnitX()));
    s.imu_gyro_body = Vec3(0.05 * std::cos(phase), 0.01, -0.02);
    s.imu_accel_body = Vec3(0.1 * std::sin(phase), -0.05, 9.81);
    for (Leg leg : kAllLegs) {
      s.q.segment<3>(jointIndex(leg, JointRole::Hip)) = Vec3(0.02 * std::sin(phase), 0.8, -1.6 + 0.01 * std::cos(phase));
      s.qd.segment<3>(jointIndex(leg, JointRole::Hip)) = Vec3(0.1 * std::cos(phase), 0.02, -0.05 * std::sin(phase));
      s.foot_force[legIndex(leg)] = loaded[legIndex(leg)] ? 60.0 : 0.0;
    }
  }
  return samples;
}

void update(benchmark::State& state, std::array<bool, kNumLegs> stance) {
  LinearKalmanFilter kf(go1Model());
  std::array<SensorData, kSamples> samples = swayingSamples(stance);
  ContactExpectation contacts;
  contacts.stance = stance;
  for (int l = 0; l < kNumLegs; ++l) contacts.stance_progress[l] = stance[l] ? 0.5 : 0.0;
  double t = 0.0;
  int k = 0;
  auto next = [&] {
    SensorData& s = samples[k];
    s.time = t;
    t += kDt;
    k = (k + 1) % kSamples;
    return kf.update(s, contacts);
  };
  for (int warm_up = 0; warm_up < 2000; ++warm_up) next();  // steady-state covariance
  for (auto _ : state) {
    bool ok = next();
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(kf.state().velocity_world.data());
  }
}

void legKinematics(benchmark::State& state) {
  const model::LegGeometry leg = go1Model().legGeometry(Leg::FR);
  std::array<Vec3, kSamples> q;
  for (int k = 0; k < kSamples; ++k) q[k] = Vec3(0.1 * std::sin(k), 0.8 + 0.2 * std::cos(k), -1.6 + 0.1 * std::sin(2 * k));
  int k = 0;
  for (auto _ : state) {
    model::FootKinematics fk = model::legForwardKinematics(leg, q[k]);
    benchmark::DoNotOptimize(fk);
    k = (k + 1) % kSamples;
  }
}

BENCHMARK_CAPTURE(update, trot_2_feet_trusted, std::array<bool, kNumLegs>{true, false, false, true})
    ->Unit(benchmark::kMicrosecond)->Repetitions(10)->DisplayAggregatesOnly(true);
BENCHMARK_CAPTURE(update, stand_4_feet_trusted, std::array<bool, kNumLegs>{true, true, true, true})
    ->Unit(benchmark::kMicrosecond)->Repetitions(10)->DisplayAggregatesOnly(true);
BENCHMARK_CAPTURE(update, no_feet_trusted, std::array<bool, kNumLegs>{false, false, false, false})
    ->Unit(benchmark::kMicrosecond)->Repetitions(10)->DisplayAggregatesOnly(true);
BENCHMARK(legKinematics)->Unit(benchmark::kNanosecond)->Repetitions(10)->DisplayAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
