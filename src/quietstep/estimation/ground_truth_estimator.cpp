#include "quietstep/estimation/state_estimator.h"

#include <stdexcept>

namespace quietstep::estimation {

GroundTruthEstimator::GroundTruthEstimator(TruthSource source) : source_(std::move(source)) {
  if (!source_) throw std::invalid_argument("GroundTruthEstimator: no truth source");
}

bool GroundTruthEstimator::update(const SensorData& /*sensors*/, const ContactExpectation& /*contacts*/) {
  state_ = source_();
  return true;
}

}  // namespace quietstep::estimation
