#pragma once
// The whole-body model of the robot, computed with MuJoCo's own functions on a
// controller-owned mjData, from the same MJCF the simulator loads (or a
// deliberately different one, for model-mismatch tests).
//
// Generalised velocities are MuJoCo's for a free-floating base:
//   [v_world (3), omega_body (3), qd (12, Unitree order)],
// the same order as RobotState. All positions and Jacobians are in the world frame.
#include <array>
#include <memory>
#include <stdexcept>
#include <string>

#include "quietstep/common/legs.h"
#include "quietstep/common/types.h"

struct mjModel_;
struct mjData_;

namespace quietstep::model {

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Mat3x18 = Eigen::Matrix<double, 3, kNumDofs>;

// Fixed geometry of one leg, read from the MJCF.
struct LegGeometry {
  Vec3 hip_body = Vec3::Zero();  // abduction joint origin in the trunk frame
  double thigh_offset_y = 0.0;   // signed lateral offset of the thigh joint from the hip (left > 0)
  double thigh_length = 0.0;
  double calf_length = 0.0;      // knee to foot centre
  double foot_radius = 0.0;
};

class RobotModel {
 public:
  // Loads the MJCF; throws ModelError naming the file and MuJoCo's message.
  explicit RobotModel(const std::string& mjcf_path);
  ~RobotModel();
  RobotModel(const RobotModel&) = delete;
  RobotModel& operator=(const RobotModel&) = delete;

  // Recomputes kinematics, mass matrix, bias forces, Jacobians and J̇q̇ at `state`.
  void update(const RobotState& state);

  const Mat18& massMatrix() const { return mass_matrix_; }
  // Coriolis, centrifugal and gravity forces: M q̈ + bias = S^T tau + J^T f.
  const Vec18& biasForces() const { return bias_; }
  // M^{-1}, from the factorisation MuJoCo computed.
  const Mat18& massMatrixInverse() const { return mass_matrix_inverse_; }

  const Vec3& footPosition(Leg leg) const { return feet_[legIndex(leg)].position; }
  const Vec3& footVelocity(Leg leg) const { return feet_[legIndex(leg)].velocity; }
  const Mat3x18& footJacobian(Leg leg) const { return feet_[legIndex(leg)].jacobian; }
  // J̇ q̇ of the foot point (its acceleration when q̈ = 0).
  const Vec3& footJdotQdot(Leg leg) const { return feet_[legIndex(leg)].jdot_qdot; }
  // The ground reaction force on `leg`'s foot (world frame) that the joint torques `tau` hold at the
  // state of the last update(): the leg's rows of the dynamics, J_leg^T f = bias_leg - tau_leg, with
  // the leg's own acceleration neglected (its links are light). Zero if the leg is singular.
  Vec3 footForceFromTorques(Leg leg, const Vec12& tau) const;

  const Vec3& comPosition() const { return com_world_; }
  // Composite inertia of the whole robot about its COM, world axes.
  const Mat3& compositeInertiaWorld() const { return composite_inertia_world_; }
  double totalMass() const { return total_mass_; }

  // COM offset and composite inertia (about the COM) in the trunk frame for a joint
  // configuration with the trunk at the origin; used for the single-rigid-body model.
  // Leaves the state of the last update() in place.
  void compositeAtPose(const Vec12& q, Vec3& com_body, Mat3& inertia_body);
  // Foot positions (trunk frame) for a joint configuration.
  std::array<Vec3, kNumLegs> footPositionsBody(const Vec12& q);

  const LegGeometry& legGeometry(Leg leg) const { return legs_[legIndex(leg)]; }
  // The "imu" site in the trunk frame (zero if the model has none on the trunk).
  const Vec3& imuPositionBody() const { return imu_position_body_; }
  const Vec12& jointLowerLimits() const { return q_min_; }
  const Vec12& jointUpperLimits() const { return q_max_; }
  const Vec12& torqueLimits() const { return tau_max_; }

  const mjModel_* mujocoModel() const { return model_; }

 private:
  struct FootData {
    Vec3 position = Vec3::Zero();
    Vec3 velocity = Vec3::Zero();
    Mat3x18 jacobian = Mat3x18::Zero();
    Vec3 jdot_qdot = Vec3::Zero();
  };
  void setState(const RobotState& state);
  void computeFeet();
  void computeComposite();
  void readGeometry();

  RobotState state_;
  mjModel_* model_ = nullptr;
  mjData_* data_ = nullptr;
  std::array<int, kNumLegs> foot_site_{};
  int trunk_body_ = -1;
  double total_mass_ = 0.0;
  std::array<LegGeometry, kNumLegs> legs_;
  Vec3 imu_position_body_ = Vec3::Zero();
  Vec12 q_min_, q_max_, tau_max_;

  Mat18 mass_matrix_, mass_matrix_inverse_;
  Vec18 bias_;
  std::array<FootData, kNumLegs> feet_;
  Vec3 com_world_ = Vec3::Zero();
  Mat3 composite_inertia_world_ = Mat3::Zero();
};

}  // namespace quietstep::model
