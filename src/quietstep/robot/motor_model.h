#pragma once
// The torque a Go1 joint motor can deliver. Besides the fixed torque limit (the MJCF
// actuator ctrlrange), a voltage-limited motor loses motoring torque with speed: full
// torque up to a corner speed, then a linear fall to zero at the no-load speed.
// Braking (torque against the motion) keeps the full limit.
#include <array>

namespace quietstep::robot {

struct MotorModelConfig {
  bool torque_speed_limit = true;
  // No-load joint speed per joint role (hip, thigh, knee): the URDF-24 velocity limits.
  std::array<double, 3> no_load_speed = {30.1, 30.1, 20.06};  // rad/s
  double corner_fraction = 0.5;  // full torque up to this fraction of the no-load speed

  // Throws std::invalid_argument naming the bad field.
  void validate() const;
};

// `tau` saturated to what the motor can deliver at joint speed `qd`.
double saturateMotorTorque(double tau, double qd, double torque_limit, double no_load_speed, double corner_fraction);

}  // namespace quietstep::robot
