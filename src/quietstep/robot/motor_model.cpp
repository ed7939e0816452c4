#include "quietstep/robot/motor_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace quietstep::robot {

void MotorModelConfig::validate() const {
  for (double s : no_load_speed)
    if (!(std::isfinite(s) && s > 0.0)) throw std::invalid_argument("motors.no_load_speed must be finite and > 0");
  if (!(corner_fraction >= 0.0 && corner_fraction < 1.0))
    throw std::invalid_argument("motors.corner_fraction must be in [0, 1)");
}

double saturateMotorTorque(double tau, double qd, double torque_limit, double no_load_speed, double corner_fraction) {
  double available = torque_limit;
  const bool motoring = tau * qd > 0.0;
  if (motoring) {
    const double corner = corner_fraction * no_load_speed;
    const double fraction = (no_load_speed - std::abs(qd)) / (no_load_speed - corner);
    available = torque_limit * std::clamp(fraction, 0.0, 1.0);
  }
  return std::clamp(tau, -available, available);
}

}  // namespace quietstep::robot
