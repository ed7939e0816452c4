#pragma once
// Builds the MPC problem of one update from the state, the desired body motion and
// the footstep plan. The MPC works on the COM; the controller on the trunk origin:
// the COM offset (trunk frame) converts between the two.
#include "quietstep/mpc/mpc_problem.h"
#include "quietstep/planning/footstep_planner.h"

namespace quietstep::control {

struct MpcProblemInputs {
  double time = 0.0;
  int horizon = 20;
  double dt = 0.025;
  RobotState state;                            // estimated
  Vec3 com_world = Vec3::Zero();               // from the whole-body model
  Vec3 desired_position_world = Vec3::Zero();  // trunk origin reference at `time`
  double desired_yaw = 0.0;
  double desired_pitch = 0.0;                  // rad, following the terrain (stairs); 0 on flat ground
  planning::VelocityCommand command;
  double foot_radius = 0.02;
  mpc::SrbParams params;
};

mpc::MpcProblem buildMpcProblem(const MpcProblemInputs& in, const planning::FootstepPlanner& footsteps,
                                const planning::BodyMotion& body);

}  // namespace quietstep::control
