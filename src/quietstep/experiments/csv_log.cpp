#include "quietstep/experiments/csv_log.h"

#include <stdexcept>

#include "quietstep/common/so3.h"

namespace quietstep::experiments {

namespace {
std::string jointName(int i) {
  return std::string(legName(legFromIndex(i / 3))) + "_" + std::string(jointRoleName(static_cast<JointRole>(i % 3)));
}
}  // namespace

CsvLog::CsvLog(const std::string& path) : file_(path, "the log"), out_(file_.stream()) {
  out_.precision(6);
  writeHeader();
}

void CsvLog::writeHeader() {
  out_ << "t,mode,x,y,z,qw,qx,qy,qz,roll,pitch,yaw,vx,vy,vz,wx_body,wy_body,wz_body";
  for (const char* kind : {"q", "qd", "tau"})
    for (int i = 0; i < kNumJoints; ++i) out_ << "," << kind << "_" << jointName(i);
  for (Leg leg : kAllLegs) out_ << ",contact_" << legName(leg);
  for (Leg leg : kAllLegs) out_ << ",force_" << legName(leg);
  for (Leg leg : kAllLegs) out_ << ",planned_stance_" << legName(leg);
  out_ << ",cmd_vx,cmd_vy,cmd_yaw_rate,mpc_updated,mpc_solve_ms,wbc_ms";
  // The controller's estimate (at the sensor sample) and the sensor check's verdict.
  out_ << ",est_x,est_y,est_z,est_roll,est_pitch,est_yaw,est_vx,est_vy,est_vz,sensor_issue";
  for (Leg leg : kAllLegs)
    for (const char* axis : {"x", "y", "z"}) out_ << ",foot_v" << axis << "_" << legName(leg);
  // Terrain: the stair behaviour's phase, the ground under each foot as planned, the pitch reference,
  // and the true feet (for footholds on a map figure).
  out_ << ",non_foot_contact,stair_phase,des_pitch";
  for (Leg leg : kAllLegs) out_ << ",ground_" << legName(leg);
  for (Leg leg : kAllLegs)
    for (const char* axis : {"x", "y", "z"}) out_ << ",foot_" << axis << "_" << legName(leg);
  // The controller's planned touchdowns (swing) and footholds (stance), in its estimated world frame.
  for (Leg leg : kAllLegs)
    for (const char* axis : {"x", "y", "z"}) out_ << ",touchdown_" << axis << "_" << legName(leg);
  // The ground reaction forces the MPC plans and the WBIC commands, world frame (slip diagnosis:
  // their tangential share against the friction cone).
  for (const char* source : {"mpc", "wbc"})
    for (Leg leg : kAllLegs)
      for (const char* axis : {"x", "y", "z"}) out_ << "," << source << "_f" << axis << "_" << legName(leg);
  // Slip detection and the friction coefficient the controller uses after it.
  for (Leg leg : kAllLegs) out_ << ",slip_" << legName(leg);
  out_ << ",friction_estimate,ext_fx,ext_fy,ext_fz";
  out_ << "\n";
}

void CsvLog::write(const sim::TickSample& s) {
  const RobotState& st = s.truth->state;
  const Vec3 rpy = so3::rollPitchYaw(st.rotation());
  const Quat& q = st.orientation;
  out_ << s.time << "," << behavior::toString(s.info->mode);
  for (double v : {st.position_world.x(), st.position_world.y(), st.position_world.z(), q.w(), q.x(), q.y(), q.z(),
                   rpy.x(), rpy.y(), rpy.z(), st.velocity_world.x(), st.velocity_world.y(), st.velocity_world.z(),
                   st.omega_body.x(), st.omega_body.y(), st.omega_body.z()})
    out_ << "," << v;
  for (int i = 0; i < kNumJoints; ++i) out_ << "," << st.q[i];
  for (int i = 0; i < kNumJoints; ++i) out_ << "," << st.qd[i];
  for (int i = 0; i < kNumJoints; ++i) out_ << "," << s.sensors->tau_est[i];
  for (int l = 0; l < kNumLegs; ++l) out_ << "," << (s.truth->foot_normal_force[l] > 0.0 ? 1 : 0);
  for (int l = 0; l < kNumLegs; ++l) out_ << "," << s.truth->foot_normal_force[l];
  for (int l = 0; l < kNumLegs; ++l) out_ << "," << (s.info->planned_stance[l] ? 1 : 0);
  out_ << "," << s.info->command.vx << "," << s.info->command.vy << "," << s.info->command.yaw_rate << ","
       << (s.info->mpc_updated ? 1 : 0) << "," << 1e3 * s.info->mpc_solve_time_s << "," << 1e3 * s.info->wbc_time_s;
  writeEstimate(s);
}

void CsvLog::writeEstimate(const sim::TickSample& s) {
  const RobotState& e = s.estimate != nullptr ? *s.estimate : s.truth->state;
  const Vec3 rpy = so3::rollPitchYaw(e.rotation());
  for (double v : {e.position_world.x(), e.position_world.y(), e.position_world.z(), rpy.x(), rpy.y(), rpy.z(),
                   e.velocity_world.x(), e.velocity_world.y(), e.velocity_world.z()})
    out_ << "," << v;
  out_ << "," << safety::toString(s.info->sensor_issue);
  for (int l = 0; l < kNumLegs; ++l)
    for (int k = 0; k < 3; ++k) out_ << "," << s.truth->foot_velocity_world[l][k];
  out_ << "," << (s.truth->non_foot_contact ? 1 : 0) << "," << behavior::toString(s.info->stair_phase) << ","
       << s.info->desired_pitch;
  for (int l = 0; l < kNumLegs; ++l) out_ << "," << s.info->ground_height[l];
  for (int l = 0; l < kNumLegs; ++l)
    for (int k = 0; k < 3; ++k) out_ << "," << s.truth->foot_position_world[l][k];
  for (int l = 0; l < kNumLegs; ++l)
    for (int k = 0; k < 3; ++k) out_ << "," << s.info->foot_touchdown_world[l][k];
  for (int i = 0; i < 3 * kNumLegs; ++i) out_ << "," << s.info->mpc_forces_world[i];
  for (int i = 0; i < 3 * kNumLegs; ++i) out_ << "," << s.info->wbc_forces_world[i];
  for (int l = 0; l < kNumLegs; ++l) out_ << "," << (s.info->slipping[l] ? 1 : 0);
  out_ << "," << s.info->friction_coefficient;
  for (int k = 0; k < 3; ++k) out_ << "," << s.info->external_force_world[k];
  out_ << "\n";
  file_.check();  // a full disk ends the run with an error naming the log, not at its end
}

}  // namespace quietstep::experiments
