#pragma once
// SO(3) helpers: hat/vee, exponential and logarithm maps, quaternion
// conversions in MuJoCo's (w, x, y, z) order.
#include "quietstep/common/types.h"

namespace quietstep::so3 {

// [v]x such that hat(a) * b = a.cross(b).
Mat3 hat(const Vec3& v);
// Inverse of hat on the skew-symmetric part of m: vee(hat(v)) = v.
Vec3 vee(const Mat3& m);
// Rodrigues' formula; exact for any angle.
Mat3 exp(const Vec3& phi);
// Rotation vector of R, angle in [0, pi].
Vec3 log(const Mat3& R);
// Right Jacobian J_r(phi): exp(phi + d) ~= exp(phi) exp(J_r(phi) d).
Mat3 rightJacobian(const Vec3& phi);
Mat3 rightJacobianInverse(const Vec3& phi);

// Quaternion from MuJoCo's 4-array (w, x, y, z) and back.
Quat quatFromWxyz(const double* wxyz);
void quatToWxyz(const Quat& q, double* wxyz);

// Z-Y-X Euler angles (roll, pitch, yaw) of a body->world rotation, for logs and limits.
Vec3 rollPitchYaw(const Mat3& R);
Mat3 rotationZ(double yaw);
// Rotation about the y axis (positive pitch: nose down in the body convention x forward, z up).
Mat3 rotationY(double pitch);

}  // namespace quietstep::so3
