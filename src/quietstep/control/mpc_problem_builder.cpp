#include "quietstep/control/mpc_problem_builder.h"

#include "quietstep/common/so3.h"

namespace quietstep::control {

mpc::MpcProblem buildMpcProblem(const MpcProblemInputs& in, const planning::FootstepPlanner& footsteps,
                                const planning::BodyMotion& body) {
  mpc::MpcProblem p;
  p.time = in.time;
  p.dt = in.dt;
  p.horizon = in.horizon;
  p.params = in.params;

  const Mat3 R = in.state.rotation();
  const Vec3 com_offset_world = in.com_world - in.state.position_world;
  const Vec3 com_offset_body = R.transpose() * com_offset_world;
  p.x0.com_world = in.com_world;
  p.x0.rotation = R;
  // COM velocity of the trunk-fixed COM point (leg motion neglected).
  p.x0.velocity_world = in.state.velocity_world + (R * in.state.omega_body).cross(com_offset_world);
  p.x0.omega_body = in.state.omega_body;

  planning::BodyReferencePoint start;
  start.position_world = in.desired_position_world;
  start.yaw = in.desired_yaw;
  const auto reference = planning::bodyReferenceTrajectory(start, in.command, in.dt, in.horizon);
  p.reference.resize(in.horizon);
  for (int k = 0; k < in.horizon; ++k) {
    mpc::SrbState& r = p.reference[k];
    r.rotation = so3::rotationZ(reference[k].yaw) * so3::rotationY(in.desired_pitch);
    r.com_world = reference[k].position_world + r.rotation * com_offset_body;
    r.velocity_world = reference[k].velocity_world;
    r.omega_body = Vec3(0.0, 0.0, reference[k].yaw_rate);
  }

  footsteps.predictHorizon(in.time, in.horizon, in.dt, body, p.contacts, p.feet_world);
  // Forces act at the contact point, one foot radius below the foot centre.
  for (auto& feet : p.feet_world)
    for (Vec3& f : feet) f.z() -= in.foot_radius;
  return p;
}

}  // namespace quietstep::control
