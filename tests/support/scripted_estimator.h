#pragma once
// A state estimator whose state the test sets directly (it ignores the sensor samples), for
// controller tests that script the estimate.
#include <string>

#include "quietstep/estimation/state_estimator.h"

namespace quietstep::testing_support {

class ScriptedEstimator final : public estimation::StateEstimator {
 public:
  explicit ScriptedEstimator(RobotState* state) : state_(state) {}
  std::string name() const override { return "scripted"; }
  bool update(const SensorData&, const estimation::ContactExpectation&) override { return true; }
  const RobotState& state() const override { return *state_; }

 private:
  RobotState* state_;
};

}  // namespace quietstep::testing_support
