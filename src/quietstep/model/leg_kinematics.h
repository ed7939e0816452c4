#pragma once
// Analytic forward kinematics of one Go1 leg, in the trunk frame, from the leg
// geometry read off the MJCF (RobotModel::legGeometry). No MuJoCo call: cheap
// enough for the estimator at every tick.
//
// Chain (docs/conventions.md): abduction about the trunk x axis at hip_body; the
// thigh joint offset laterally by thigh_offset_y; hip pitch about y; thigh_length
// down to the knee; knee about y; calf_length down to the foot centre.
#include "quietstep/common/legs.h"
#include "quietstep/common/types.h"
#include "quietstep/model/robot_model.h"

namespace quietstep::model {

struct FootKinematics {
  Vec3 position_body = Vec3::Zero();  // foot centre, trunk frame
  Mat3 jacobian_body = Mat3::Zero();  // d position_body / d (hip, thigh, calf)
};

// q_leg: the leg's (hip, thigh, calf) angles.
FootKinematics legForwardKinematics(const LegGeometry& leg, const Vec3& q_leg);

// Angular velocity of the calf (and the foot sphere welded to it) relative to the trunk,
// in the trunk frame: the hip rate about x plus the thigh and knee rates about the
// abducted y axis.
Vec3 calfAngularVelocityBody(const Vec3& q_leg, const Vec3& qd_leg);

// The three angles of `leg` from the 12-vector of joint quantities.
inline Vec3 legJoints(const Vec12& q, Leg leg) { return q.segment<3>(jointIndex(leg, JointRole::Hip)); }

}  // namespace quietstep::model
