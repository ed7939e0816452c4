#pragma once
// Shared fixtures of the WBC tests: random and representative Go1 states, an independent
// MuJoCo kinematics probe for finite differences, feasible reaction forces and a
// reference lexicographic (strict task priority) least-squares solver.
#include <mujoco/mujoco.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <initializer_list>
#include <random>
#include <string>
#include <vector>

#include "quietstep/common/so3.h"
#include "quietstep/model/robot_model.h"
#include "quietstep/wbc/wbc_task.h"
#include "quietstep/wbc/wbic.h"

namespace quietstep::wbc::support {

inline Vec18 velocityVector(const RobotState& s) {
  Vec18 v;
  v << s.velocity_world, s.omega_body, s.qd;
  return v;
}

// Joint angles inside the MJCF limits, velocities of a brisk gait (as in test_robot_model.cpp).
inline RobotState randomState(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RobotState s;
  s.position_world = Vec3(u(rng), u(rng), 0.3 + 0.05 * u(rng));
  s.orientation = Quat(Eigen::AngleAxisd(0.3 * u(rng), Vec3::UnitX()) * Eigen::AngleAxisd(0.3 * u(rng), Vec3::UnitY()) *
                       Eigen::AngleAxisd(3.0 * u(rng), Vec3::UnitZ()));
  s.velocity_world = Vec3(u(rng), u(rng), 0.3 * u(rng));
  s.omega_body = 2.0 * Vec3(u(rng), u(rng), u(rng));
  for (Leg leg : kAllLegs) {
    s.q[jointIndex(leg, JointRole::Hip)] = 0.3 * u(rng);
    s.q[jointIndex(leg, JointRole::Thigh)] = 0.85 + 0.3 * u(rng);
    s.q[jointIndex(leg, JointRole::Calf)] = -1.7 + 0.3 * u(rng);
  }
  for (int i = 0; i < kNumJoints; ++i) s.qd[i] = 3.0 * u(rng);
  return s;
}

// The robot standing still: trunk level at 0.30 m, the stand-up pose (0, 0.8, -1.6).
inline RobotState standingState() {
  RobotState s;
  s.position_world = Vec3(0.0, 0.0, 0.30);
  for (Leg leg : kAllLegs) {
    s.q[jointIndex(leg, JointRole::Hip)] = 0.0;
    s.q[jointIndex(leg, JointRole::Thigh)] = 0.8;
    s.q[jointIndex(leg, JointRole::Calf)] = -1.6;
  }
  return s;
}

// Mid-stance of a 0.5 m/s trot: FR + RL on the ground sweeping back, FL + RR swinging
// forward with tucked knees, small body rates.
inline RobotState trotState() {
  RobotState s;
  s.position_world = Vec3(0.2, 0.01, 0.29);
  s.orientation = Quat(Eigen::AngleAxisd(0.03, Vec3::UnitZ()) * Eigen::AngleAxisd(0.02, Vec3::UnitY()) *
                       Eigen::AngleAxisd(-0.01, Vec3::UnitX()));
  s.velocity_world = Vec3(0.5, 0.02, -0.03);
  s.omega_body = Vec3(0.1, -0.15, 0.05);
  const auto set = [&s](Leg leg, double hip, double thigh, double calf, double hip_d, double thigh_d, double calf_d) {
    s.q.segment<3>(footBlock(leg)) = Vec3(hip, thigh, calf);
    s.qd.segment<3>(footBlock(leg)) = Vec3(hip_d, thigh_d, calf_d);
  };
  set(Leg::FR, -0.02, 0.85, -1.65, 0.05, 1.2, -0.6);  // stance
  set(Leg::RL, 0.03, 0.95, -1.70, -0.05, 1.1, -0.5);  // stance
  set(Leg::FL, 0.05, 0.60, -2.10, 0.2, -3.0, 2.0);    // swing
  set(Leg::RR, -0.04, 0.70, -2.20, -0.2, -2.5, 1.5);  // swing
  return s;
}

inline ContactSet contactsOf(std::initializer_list<Leg> stance_legs) {
  ContactSet c;
  for (Leg leg : stance_legs) c.stance[legIndex(leg)] = true;
  return c;
}

// Reaction forces strictly inside the friction pyramid of `mu` with f_z in [20, 0.4 f_max];
// zero for swing feet.
inline Vec12 feasibleForces(std::mt19937& rng, const ContactSet& contacts, double mu, double max_normal_force) {
  std::uniform_real_distribution<double> fz(20.0, 0.4 * max_normal_force), u(-0.8, 0.8);
  Vec12 f = Vec12::Zero();
  for (Leg leg : kAllLegs) {
    if (!contacts.stance[legIndex(leg)]) continue;
    const double z = fz(rng);
    f.segment<3>(footBlock(leg)) = Vec3(u(rng) * mu * z, u(rng) * mu * z, z);
  }
  return f;
}

// Kinematics on an mjData of our own, independent of RobotModel's bookkeeping; the free joint is
// moved with MuJoCo's mj_integratePos, so the finite differences below check the
// [v_world, omega_body, qd] convention against MuJoCo itself.
class MujocoProbe {
 public:
  explicit MujocoProbe(const mjModel* m) : m_(m), d_(mj_makeData(m)) {
    trunk_ = mj_name2id(m, mjOBJ_BODY, "trunk");
    for (Leg leg : kAllLegs)
      foot_site_[legIndex(leg)] = mj_name2id(m, mjOBJ_SITE, (std::string(legName(leg)) + "_foot").c_str());
  }
  ~MujocoProbe() { mj_deleteData(d_); }
  MujocoProbe(const MujocoProbe&) = delete;
  MujocoProbe& operator=(const MujocoProbe&) = delete;

  // The configuration of `s` moved along generalised velocity `v` for time h.
  RobotState integrate(const RobotState& s, const Vec18& v, double h) const {
    std::vector<mjtNum> qpos(m_->nq);
    toQpos(s, qpos.data());
    mj_integratePos(m_, qpos.data(), v.data(), h);
    RobotState out = s;
    out.position_world = Vec3(qpos[0], qpos[1], qpos[2]);
    out.orientation = so3::quatFromWxyz(qpos.data() + 3).normalized();
    for (int i = 0; i < kNumJoints; ++i) out.q[i] = qpos[7 + i];
    return out;
  }

  void setConfiguration(const RobotState& s) {
    toQpos(s, d_->qpos);
    mj_kinematics(m_, d_);
  }
  Vec3 trunkPosition() const { return Vec3(d_->xpos + 3 * trunk_); }
  Mat3 trunkRotation() const {
    return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d_->xmat + 9 * trunk_);
  }
  Vec3 footPosition(Leg leg) const { return Vec3(d_->site_xpos + 3 * foot_site_[legIndex(leg)]); }

 private:
  static void toQpos(const RobotState& s, mjtNum* qpos) {
    for (int i = 0; i < 3; ++i) qpos[i] = s.position_world[i];
    so3::quatToWxyz(s.orientation.normalized(), qpos + 3);
    for (int i = 0; i < kNumJoints; ++i) qpos[7 + i] = s.q[i];
  }

  const mjModel* m_;
  mjData* d_;
  int trunk_ = -1;
  std::array<int, kNumLegs> foot_site_{};
};

// Rotation vector of R by Eigen's angle-axis conversion (independent of so3::log).
inline Vec3 rotationVector(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// One level of a strict task hierarchy: achieve J x = target as well as possible.
struct Level {
  MatX J;
  VecX target;
};

// Reference solution of the strict hierarchy by plain lexicographic least squares: level k is
// solved in the (Euclidean, orthonormal) null space of levels 0..k-1. A direction of J_k Z counts
// when its singular value exceeds both relative_tol times the largest one and 1e-9 times the size of
// J_k itself (so a level with nothing left, J_k Z ~ round-off, is skipped). Returns the x of minimum
// Euclidean norm among the lexicographic optima. What a level achieves, J_k x, is unique and does not
// depend on the metric of the null spaces, so it is also the reference for the dynamically
// consistent (A-metric) cascade of the WBIC.
inline VecX lexicographicSolve(const std::vector<Level>& levels, int n, double relative_tol = 1e-9) {
  VecX x = VecX::Zero(n);
  MatX Z = MatX::Identity(n, n);  // orthonormal basis of what is still free
  for (const Level& level : levels) {
    if (Z.cols() == 0) break;
    if (level.J.rows() == 0) continue;
    const MatX JZ = level.J * Z;
    Eigen::JacobiSVD<MatX> svd(JZ, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const VecX& s = svd.singularValues();
    const double cutoff = std::max(relative_tol * (s.size() > 0 ? s[0] : 0.0), 1e-9 * level.J.norm());
    int rank = 0;
    while (rank < s.size() && s[rank] > cutoff) ++rank;
    const VecX residual = level.target - level.J * x;
    VecX y = VecX::Zero(Z.cols());
    for (int i = 0; i < rank; ++i) y += svd.matrixV().col(i) * (svd.matrixU().col(i).dot(residual) / s[i]);
    x += Z * y;
    Z = Z * svd.matrixV().rightCols(Z.cols() - rank);
  }
  return x;
}

}  // namespace quietstep::wbc::support
