#include "quietstep/common/so3.h"

#include <algorithm>
#include <cmath>

namespace quietstep::so3 {

Mat3 hat(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Vec3 vee(const Mat3& m) {
  return 0.5 * Vec3(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

Mat3 exp(const Vec3& phi) {
  const double theta = phi.norm();
  const Mat3 K = hat(phi);
  if (theta < 1e-8) return Mat3::Identity() + K + 0.5 * K * K;
  const double a = std::sin(theta) / theta;
  const double b = (1.0 - std::cos(theta)) / (theta * theta);
  return Mat3::Identity() + a * K + b * K * K;
}

Vec3 log(const Mat3& R) {
  // vee(R) = sin(theta) a and trace(R) = 1 + 2 cos(theta). atan2 keeps the angle accurate
  // near 0 and pi, where acos(cos_theta) loses half the digits (and sin(theta) with them).
  const Vec3 v = vee(R);
  const double sin_theta = v.norm();
  const double cos_theta = 0.5 * (R.trace() - 1.0);
  const double theta = std::atan2(sin_theta, cos_theta);
  // First order: R ~ I + hat(phi).
  if (theta < 1e-8) return v;
  if (M_PI - theta < 1e-3) {
    // Near pi the skew part vanishes; take the axis from the symmetric part,
    // (R + R^T) / 2 = cos(theta) I + (1 - cos(theta)) a a^T.
    const Mat3 B = (0.5 * (R + R.transpose()) - cos_theta * Mat3::Identity()) / (1.0 - cos_theta);
    int k = 0;
    B.diagonal().maxCoeff(&k);
    Vec3 axis = B.col(k) / std::sqrt(std::max(B(k, k), 1e-12));
    axis.normalize();
    // Fix the sign with the (small) skew part.
    if (axis.dot(v) < 0.0) axis = -axis;
    return theta * axis;
  }
  return theta / sin_theta * v;
}

Mat3 rightJacobian(const Vec3& phi) {
  const double theta = phi.norm();
  const Mat3 K = hat(phi);
  if (theta < 1e-6) return Mat3::Identity() - 0.5 * K + K * K / 6.0;
  const double t2 = theta * theta;
  return Mat3::Identity() - (1.0 - std::cos(theta)) / t2 * K + (theta - std::sin(theta)) / (t2 * theta) * K * K;
}

Mat3 rightJacobianInverse(const Vec3& phi) {
  const double theta = phi.norm();
  const Mat3 K = hat(phi);
  if (theta < 1e-6) return Mat3::Identity() + 0.5 * K + K * K / 12.0;
  const double t2 = theta * theta;
  const double c = 1.0 / t2 - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  return Mat3::Identity() + 0.5 * K + c * K * K;
}

Quat quatFromWxyz(const double* wxyz) { return Quat(wxyz[0], wxyz[1], wxyz[2], wxyz[3]); }

void quatToWxyz(const Quat& q, double* wxyz) {
  wxyz[0] = q.w();
  wxyz[1] = q.x();
  wxyz[2] = q.y();
  wxyz[3] = q.z();
}

Vec3 rollPitchYaw(const Mat3& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return Vec3(roll, pitch, yaw);
}

Mat3 rotationZ(double yaw) {
  return Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
}

Mat3 rotationY(double pitch) {
  return Eigen::AngleAxisd(pitch, Vec3::UnitY()).toRotationMatrix();
}

}  // namespace quietstep::so3
