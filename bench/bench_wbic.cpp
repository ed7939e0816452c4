// One whole-body control tick on the Go1, as LocomotionController::wholeBodyCommand runs it: build the
// tasks (trunk orientation, trunk position, one per swing foot), Wbic::solve (task cascade, relaxation
// QP, torques) and kinematicWbc (joint position/velocity commands). RobotModel::update, which the
// controller runs once per tick before all of this, is measured on its own.
//
// Two states: mid-stance of a 0.5 m/s trot (FR + RL in stance, FL + RR swinging: 4 tasks, a 12-variable
// QP with 12 inequalities) and standing on four feet (2 tasks, 18 variables, 24 inequalities). Gains and
// WBIC weights are the controller's defaults (WbicConfig).
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "quietstep/common/paths.h"
#include "quietstep/common/so3.h"
#include "quietstep/model/robot_model.h"
#include "quietstep/wbc/kin_wbc.h"
#include "quietstep/wbc/wbc_task.h"
#include "quietstep/wbc/wbic.h"

namespace {

using namespace quietstep;
using namespace quietstep::wbc;

struct TickInput {
  RobotState state;
  ContactSet contacts;
  Vec12 forces_mpc = Vec12::Zero();
};

// Mid-stance of a 0.5 m/s trot: the stance feet sweep back, the swing feet are tucked and moving.
TickInput trot() {
  TickInput in;
  RobotState& s = in.state;
  s.position_world = Vec3(0.2, 0.01, 0.29);
  s.orientation = Quat(Eigen::AngleAxisd(0.03, Vec3::UnitZ()) * Eigen::AngleAxisd(0.02, Vec3::UnitY()) *
                       Eigen::AngleAxisd(-0.01, Vec3::UnitX()));
  s.velocity_world = Vec3(0.5, 0.02, -0.03);
  s.omega_body = Vec3(0.1, -0.15, 0.05);
  s.q << -0.02, 0.85, -1.65,  // FR stance
      0.05, 0.60, -2.10,      // FL swing
      -0.04, 0.70, -2.20,     // RR swing
      0.03, 0.95, -1.70;      // RL stance
  s.qd << 0.05, 1.2, -0.6, 0.2, -3.0, 2.0, -0.2, -2.5, 1.5, -0.05, 1.1, -0.5;
  in.contacts.stance = {true, false, false, true};
  // Roughly what the MPC plans: the weight on the two stance feet, a little forward push.
  const double fz = 13.1 * 9.81 / 2;
  in.forces_mpc.segment<3>(footBlock(Leg::FR)) = Vec3(3.0, 1.0, fz);
  in.forces_mpc.segment<3>(footBlock(Leg::RL)) = Vec3(3.0, -1.0, fz);
  return in;
}

// Standing still at 0.30 m in the stand-up pose (0, 0.8, -1.6), weight shared by the four feet.
TickInput stand() {
  TickInput in;
  in.state.position_world = Vec3(0.0, 0.0, 0.30);
  for (Leg leg : kAllLegs) {
    in.state.q.segment<3>(footBlock(leg)) = Vec3(0.0, 0.8, -1.6);
    in.contacts.stance[legIndex(leg)] = true;
    in.forces_mpc.segment<3>(footBlock(leg)) = Vec3(0.0, 0.0, 13.1 * 9.81 / 4);
  }
  return in;
}

// The controller's task list; targets slightly off the state so every command is non-trivial.
std::vector<WbcTask> buildTasks(const model::RobotModel& model, const TickInput& in) {
  const RobotState& s = in.state;
  std::vector<WbcTask> tasks;
  OrientationTarget ori;
  ori.rotation = so3::rotationZ(so3::rollPitchYaw(s.rotation()).z() + 0.01);
  tasks.push_back(bodyOrientationTask(s, ori, {Vec3::Constant(100), Vec3::Constant(10)}));
  LinearTarget pos;
  pos.position_world = s.position_world + Vec3(0.005, 0.0, 0.0);
  pos.velocity_world = Vec3(s.velocity_world.x(), 0.0, 0.0);
  tasks.push_back(bodyPositionTask(s, pos, {Vec3::Constant(100), Vec3::Constant(10)}));
  for (Leg leg : kAllLegs) {
    if (in.contacts.stance[legIndex(leg)]) continue;
    LinearTarget foot;
    foot.position_world = model.footPosition(leg) + Vec3(0.01, 0.0, 0.01);
    foot.velocity_world = Vec3(1.0, 0.0, 0.2);
    tasks.push_back(footPositionTask(model, leg, foot, {Vec3::Constant(500), Vec3::Constant(10)}));
  }
  return tasks;
}

void modelUpdate(benchmark::State& bench, const TickInput& in) {
  model::RobotModel model(projectPath("models/go1/go1.xml"));
  for (auto _ : bench) {
    model.update(in.state);
    benchmark::DoNotOptimize(model.massMatrix().data());
  }
}

void wbcTick(benchmark::State& bench, const TickInput& in) {
  model::RobotModel model(projectPath("models/go1/go1.xml"));
  model.update(in.state);
  Wbic wbic;
  WbicResult result;
  for (auto _ : bench) {
    const std::vector<WbcTask> tasks = buildTasks(model, in);
    result = wbic.solve(model, in.contacts, tasks, in.forces_mpc);
    const KinWbcResult kin = kinematicWbc(model, in.state, in.contacts, tasks);
    benchmark::DoNotOptimize(result.tau.data());
    benchmark::DoNotOptimize(kin.q_des.data());
  }
  if (result.status != qp::QpStatus::kSolved) bench.SkipWithError(std::string(qp::toString(result.status)).c_str());
}

// The QP-carrying part alone (cascade, relaxation QP, torques), for the breakdown of the tick.
void wbicSolve(benchmark::State& bench, const TickInput& in) {
  model::RobotModel model(projectPath("models/go1/go1.xml"));
  model.update(in.state);
  const std::vector<WbcTask> tasks = buildTasks(model, in);
  Wbic wbic;
  WbicResult result;
  for (auto _ : bench) {
    result = wbic.solve(model, in.contacts, tasks, in.forces_mpc);
    benchmark::DoNotOptimize(result.tau.data());
  }
  if (result.status != qp::QpStatus::kSolved) bench.SkipWithError(std::string(qp::toString(result.status)).c_str());
}

void BM_RobotModelUpdateTrot(benchmark::State& s) { modelUpdate(s, trot()); }
void BM_RobotModelUpdateStand(benchmark::State& s) { modelUpdate(s, stand()); }
void BM_WbcTickTrot(benchmark::State& s) { wbcTick(s, trot()); }
void BM_WbcTickStand(benchmark::State& s) { wbcTick(s, stand()); }
void BM_WbicSolveTrot(benchmark::State& s) { wbicSolve(s, trot()); }
void BM_WbicSolveStand(benchmark::State& s) { wbicSolve(s, stand()); }

BENCHMARK(BM_RobotModelUpdateTrot)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RobotModelUpdateStand)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WbcTickTrot)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WbcTickStand)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WbicSolveTrot)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WbicSolveStand)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
