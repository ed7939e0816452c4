#include "quietstep/model/leg_kinematics.h"

#include <cmath>

namespace quietstep::model {

FootKinematics legForwardKinematics(const LegGeometry& leg, const Vec3& q_leg) {
  const double s0 = std::sin(q_leg[0]), c0 = std::cos(q_leg[0]);
  const double s1 = std::sin(q_leg[1]), c1 = std::cos(q_leg[1]);
  const double s12 = std::sin(q_leg[1] + q_leg[2]), c12 = std::cos(q_leg[1] + q_leg[2]);
  const double l1 = leg.thigh_length, l2 = leg.calf_length, y = leg.thigh_offset_y;

  // Foot in the abduction frame before the abduction rotation: the pitch chain lies in
  // the x-z plane (a positive thigh angle swings the foot rearward, towards -x).
  const double x = -l1 * s1 - l2 * s12;
  const double z = -l1 * c1 - l2 * c12;

  FootKinematics out;
  // Rotation about x by the abduction angle.
  out.position_body = leg.hip_body + Vec3(x, y * c0 - z * s0, y * s0 + z * c0);
  // dx/dq1 = z, dz/dq1 = -x; dx/dq2 = -l2 c12, dz/dq2 = l2 s12.
  out.jacobian_body.col(0) = Vec3(0.0, -y * s0 - z * c0, y * c0 - z * s0);
  out.jacobian_body.col(1) = Vec3(z, x * s0, -x * c0);
  out.jacobian_body.col(2) = Vec3(-l2 * c12, -l2 * s12 * s0, l2 * s12 * c0);
  return out;
}

Vec3 calfAngularVelocityBody(const Vec3& q_leg, const Vec3& qd_leg) {
  const Vec3 pitch_axis_body(0.0, std::cos(q_leg[0]), std::sin(q_leg[0]));  // y rotated by the abduction
  return qd_leg[0] * Vec3::UnitX() + (qd_leg[1] + qd_leg[2]) * pitch_axis_body;
}

}  // namespace quietstep::model
