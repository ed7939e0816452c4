// Tests of the SO(3) helpers against independent references: Eigen's AngleAxis and
// cross product, finite differences of the exponential map, and rotations composed
// from elementary axis rotations.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "quietstep/common/so3.h"

namespace quietstep::so3 {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Vec3(n(rng), n(rng), n(rng)).normalized();
}

// Rotation vectors with angles from tiny to pi, on random axes.
std::vector<Vec3> testRotationVectors(std::mt19937& rng) {
  // Near pi: both sides of where log() switches to the symmetric-part axis, and the
  // range where an acos-based angle loses its precision.
  const std::array<double, 16> angles = {1e-12, 1e-10, 1e-8, 2e-8, 1e-6, 1e-3, 0.3, 1.0, 2.0, 3.0,
                                         kPi - 2e-3, kPi - 5e-4, kPi - 1e-4, kPi - 1e-5, kPi - 2e-6, kPi - 1e-7};
  std::vector<Vec3> out;
  for (double a : angles) {
    for (int k = 0; k < 5; ++k) out.push_back(a * randomUnit(rng));
  }
  return out;
}

Mat3 axisAngle(const Vec3& phi) {
  const double angle = phi.norm();
  if (angle == 0.0) return Mat3::Identity();
  return Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
}

Mat3 randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  // A normalised Gaussian 4-vector is a uniformly distributed unit quaternion.
  return Quat(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

TEST(So3Hat, IsSkewAndActsAsCrossProduct) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int k = 0; k < 50; ++k) {
    const Vec3 a(u(rng), u(rng), u(rng));
    const Vec3 b(u(rng), u(rng), u(rng));
    const Mat3 A = hat(a);
    EXPECT_TRUE((A + A.transpose()).isZero(0.0)) << "hat must be exactly skew-symmetric";
    EXPECT_TRUE((A * b).isApprox(a.cross(b), 1e-14)) << "a = " << a.transpose() << ", b = " << b.transpose();
  }
}

TEST(So3Vee, InvertsHat) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int k = 0; k < 50; ++k) {
    const Vec3 v(u(rng), u(rng), u(rng));
    EXPECT_TRUE(vee(hat(v)).isApprox(v, 1e-15));
    // And hat(vee(S)) = S on skew-symmetric matrices.
    const Mat3 S = hat(v);
    EXPECT_TRUE(hat(vee(S)).isApprox(S, 1e-15));
  }
}

TEST(So3Vee, IgnoresTheSymmetricPart) {
  const Vec3 v(0.3, -1.2, 2.5);
  Mat3 sym;
  sym << 4.0, 1.0, -2.0, 1.0, 5.0, 0.5, -2.0, 0.5, 6.0;
  EXPECT_TRUE(vee(hat(v) + sym).isApprox(v, 1e-15));
}

TEST(So3Exp, MatchesEigenAngleAxis) {
  std::mt19937 rng(3);
  std::vector<Vec3> phis = testRotationVectors(rng);
  phis.push_back(Vec3::Zero());
  phis.push_back(kPi * Vec3::UnitX());
  phis.push_back(kPi * randomUnit(rng));
  for (const Vec3& phi : phis) {
    const Mat3 R = exp(phi);
    EXPECT_LT((R - axisAngle(phi)).norm(), 1e-14) << "phi = " << phi.transpose();
    EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  }
}

TEST(So3Log, InvertsExpBelowPi) {
  std::mt19937 rng(4);
  for (const Vec3& phi : testRotationVectors(rng)) {
    const Vec3 back = log(exp(phi));
    // Relative tolerance: at 1e-10 rad an absolute one would hide a wrong factor.
    const double tol = 1e-10 * phi.norm();
    EXPECT_LT((back - phi).norm(), tol) << "phi = " << phi.transpose() << " (|phi| = " << phi.norm()
                                        << "), log(exp(phi)) = " << back.transpose();
  }
}

TEST(So3Log, OfIdentityIsZero) { EXPECT_TRUE(log(Mat3::Identity()).isZero(0.0)); }

TEST(So3Log, NearPiBranch) {
  std::mt19937 rng(5);
  for (int k = 0; k < 20; ++k) {
    const Vec3 axis = randomUnit(rng);
    const Vec3 phi = (kPi - 1e-7) * axis;
    const Vec3 back = log(exp(phi));
    EXPECT_LT((back - phi).norm(), 1e-9) << "axis = " << axis.transpose() << ", got " << back.transpose();
    EXPECT_LE(back.norm(), kPi + 1e-12);
  }
}

TEST(So3Log, ExactlyPiUpToSign) {
  std::mt19937 rng(6);
  std::vector<Vec3> axes = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), Vec3(1, 1, 0).normalized()};
  for (int k = 0; k < 10; ++k) axes.push_back(randomUnit(rng));
  for (const Vec3& axis : axes) {
    const Vec3 back = log(axisAngle(kPi * axis));
    // A rotation by pi about a equals one about -a: both signs are correct.
    const double err = std::min((back - kPi * axis).norm(), (back + kPi * axis).norm());
    EXPECT_LT(err, 1e-9) << "axis = " << axis.transpose() << ", got " << back.transpose();
  }
}

TEST(So3Log, ExpOfLogIsIdentityOnRandomRotations) {
  std::mt19937 rng(7);
  for (int k = 0; k < 200; ++k) {
    const Mat3 R = randomRotation(rng);
    const Vec3 phi = log(R);
    EXPECT_LE(phi.norm(), kPi + 1e-12);
    EXPECT_LT((exp(phi) - R).norm(), 1e-12) << "R =\n" << R;
  }
}

// Column i of J_r by central differences of  exp(phi)^T exp(phi + h e_i) = exp(J_r h e_i).
Mat3 numericRightJacobian(const Vec3& phi) {
  const double h = 1e-6;
  Mat3 J;
  const Mat3 Rt = exp(phi).transpose();
  for (int i = 0; i < 3; ++i) {
    const Vec3 e = Vec3::Unit(i);
    J.col(i) = (log(Rt * exp(phi + h * e)) - log(Rt * exp(phi - h * e))) / (2.0 * h);
  }
  return J;
}

TEST(So3RightJacobian, MatchesFiniteDifferencesOfExp) {
  std::mt19937 rng(8);
  // Angles in the series branch (< 1e-6), its edge, and the closed form up to near pi.
  const std::array<double, 9> angles = {0.0, 1e-8, 5e-7, 2e-6, 0.1, 0.7, 1.5, 2.5, 3.0};
  for (double a : angles) {
    for (int k = 0; k < 4; ++k) {
      const Vec3 phi = a * randomUnit(rng);
      const Mat3 J = rightJacobian(phi);
      EXPECT_LT((J - numericRightJacobian(phi)).norm(), 1e-7) << "phi = " << phi.transpose() << "\nJ =\n" << J;
    }
  }
}

TEST(So3RightJacobian, InverseTimesJacobianIsIdentity) {
  std::mt19937 rng(9);
  const std::array<double, 10> angles = {0.0, 1e-10, 1e-7, 9e-7, 1.1e-6, 1e-4, 0.5, 1.5, 2.5, 3.0};
  for (double a : angles) {
    for (int k = 0; k < 4; ++k) {
      const Vec3 phi = a * randomUnit(rng);
      const Mat3 P = rightJacobianInverse(phi) * rightJacobian(phi);
      EXPECT_LT((P - Mat3::Identity()).norm(), 1e-10) << "phi = " << phi.transpose();
    }
  }
}

TEST(So3RollPitchYaw, RecoversZyxEulerAngles) {
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> angle(-kPi + 1e-3, kPi - 1e-3);
  std::uniform_real_distribution<double> pitch_angle(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  for (int k = 0; k < 100; ++k) {
    const double roll = angle(rng), pitch = pitch_angle(rng), yaw = angle(rng);
    const Mat3 R = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                    Eigen::AngleAxisd(roll, Vec3::UnitX()))
                       .toRotationMatrix();
    const Vec3 rpy = rollPitchYaw(R);
    EXPECT_NEAR(rpy.x(), roll, 1e-10);
    EXPECT_NEAR(rpy.y(), pitch, 1e-10);
    EXPECT_NEAR(rpy.z(), yaw, 1e-10);
  }
}

TEST(So3RollPitchYaw, SingleAxisRotations) {
  EXPECT_TRUE(rollPitchYaw(Eigen::AngleAxisd(0.4, Vec3::UnitX()).toRotationMatrix()).isApprox(Vec3(0.4, 0, 0)));
  EXPECT_TRUE(rollPitchYaw(Eigen::AngleAxisd(-0.3, Vec3::UnitY()).toRotationMatrix()).isApprox(Vec3(0, -0.3, 0)));
  EXPECT_TRUE(rollPitchYaw(Eigen::AngleAxisd(2.0, Vec3::UnitZ()).toRotationMatrix()).isApprox(Vec3(0, 0, 2.0)));
}

TEST(So3RotationZ, IsTheElementaryYawRotation) {
  const double c = std::cos(0.7), s = std::sin(0.7);
  Mat3 expected;
  expected << c, -s, 0, s, c, 0, 0, 0, 1;
  EXPECT_TRUE(rotationZ(0.7).isApprox(expected, 1e-15));
}

TEST(So3Quaternion, WxyzRoundTrip) {
  const double wxyz[4] = {0.5, -0.5, 0.5, 0.5};
  const Quat q = quatFromWxyz(wxyz);
  EXPECT_EQ(q.w(), 0.5);
  EXPECT_EQ(q.x(), -0.5);
  EXPECT_EQ(q.y(), 0.5);
  EXPECT_EQ(q.z(), 0.5);
  double back[4] = {0, 0, 0, 0};
  quatToWxyz(q, back);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(back[i], wxyz[i]) << "component " << i;
}

TEST(So3Quaternion, WxyzOrderMatchesTheRotation) {
  // MuJoCo's (cos(a/2), 0, 0, sin(a/2)) is a rotation by a about z.
  const double a = 0.9;
  const double wxyz[4] = {std::cos(a / 2), 0.0, 0.0, std::sin(a / 2)};
  EXPECT_TRUE(quatFromWxyz(wxyz).toRotationMatrix().isApprox(rotationZ(a), 1e-14));

  std::mt19937 rng(11);
  for (int k = 0; k < 20; ++k) {
    const Quat q(randomRotation(rng));
    double buf[4];
    quatToWxyz(q, buf);
    EXPECT_EQ(buf[0], q.w());
    EXPECT_TRUE(quatFromWxyz(buf).isApprox(q, 0.0));
  }
}

}  // namespace
}  // namespace quietstep::so3
