#pragma once
// State estimation interface. Implementations: the linear Kalman filter on the Go1's sensors
// (linear_kalman_filter.h, the default everywhere) and the simulator's ground truth (simulation
// only, for A/B comparisons: `--estimator ground-truth`).
#include <functional>
#include <string>

#include "quietstep/common/legs.h"
#include "quietstep/common/robot_io.h"
#include "quietstep/common/types.h"

namespace quietstep::estimation {

// What the controller expects of the contacts (from the gait schedule).
struct ContactExpectation {
  std::array<bool, kNumLegs> stance{};
  std::array<double, kNumLegs> stance_progress{};  // 0..1 through the stance, 0 in swing
  // m, height of the ground under each foot (world z; 0 on flat ground). On stairs the
  // controller fills it from the terrain map, so a foot on a step is not pulled to z = 0.
  std::array<double, kNumLegs> ground_height{};
};

class StateEstimator {
 public:
  virtual ~StateEstimator() = default;
  virtual std::string name() const = 0;
  // Incorporates one sensor sample; returns false if the sample was rejected.
  virtual bool update(const SensorData& sensors, const ContactExpectation& contacts) = 0;
  virtual const RobotState& state() const = 0;
};

// Reads the true state from the simulator (a "cheater" estimator).
class GroundTruthEstimator final : public StateEstimator {
 public:
  using TruthSource = std::function<RobotState()>;
  explicit GroundTruthEstimator(TruthSource source);
  std::string name() const override { return "ground-truth"; }
  bool update(const SensorData& sensors, const ContactExpectation& contacts) override;
  const RobotState& state() const override { return state_; }

 private:
  TruthSource source_;
  RobotState state_;
};

}  // namespace quietstep::estimation
