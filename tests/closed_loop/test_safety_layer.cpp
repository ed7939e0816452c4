// The safety layer in closed loop (MuJoCo, Go1-like sensors, lock-step): the communication
// watchdog damps a walking robot within its timeout, and a start requested while the
// sensors are still bad waits until they have been sane for safety.start_samples samples.
// Also the real-time MPC thread's refused priority: reported, and the thread keeps solving.
#include <gtest/gtest.h>
#include <linux/capability.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "quietstep/control/controller_factory.h"
#include "quietstep/estimation/linear_kalman_filter.h"
#include "quietstep/model/robot_model.h"
#include "quietstep/robot/mujoco_robot.h"
#include "quietstep/sim/session.h"
#include "support/scenarios.h"
#include "support/test_paths.h"

namespace quietstep {
namespace {

using behavior::Mode;

bool isDamping(const LowCommand& cmd, double kd) {
  for (const JointCommand& j : cmd.joints)
    if (j.kp != 0.0 || j.kd != kd || j.tau_ff != 0.0) return false;
  return true;
}

// Walking at 1 m/s, the robot stops answering: the hardware loop reports the age of the
// newest valid state, which now grows every tick. Damping follows within the timeout.
TEST(SafetyLayer, LostCommunicationDampsAWalkingRobotWithinTheTimeout) {
  sim::Session session(test::baselineWalk(1.0, 0.0, 3.0));
  const double dt = session.config().control_dt;
  const double timeout = session.config().safety.comm_timeout;
  const double last_valid = session.timeline().walk_start + 1.5;  // the newest state that ever arrives
  double stand_up_start = -1.0, damping_time = -1.0;
  for (int k = 0; k * dt < last_valid + 1.0; ++k) {
    const double t = k * dt;
    session.controller().reportCommunication(t <= last_valid ? 0.0 : t - last_valid);
    session.tick(session.scriptedCommand(t));
    const Mode mode = session.controller().mode();
    if (mode == Mode::kStandUp && stand_up_start < 0.0) stand_up_start = t;
    if (t <= last_valid) {
      ASSERT_FALSE(session.controller().stats().tripped())
          << "t " << t << ": " << session.controller().stats().fault_detail;
      ASSERT_EQ(session.fallReason(), "") << "t " << t;
    }
    if (mode == Mode::kDamping) {
      damping_time = t;
      break;
    }
  }
  // The robot drops from the keyframe onto its belly and bounces until about 0.18 s; the
  // stand-up starts once it has been still for start_samples samples (0.1 s), soon after the request.
  EXPECT_GE(stand_up_start, session.timeline().start_request);
  EXPECT_LT(stand_up_start, session.timeline().start_request + 0.1);
  // It was walking when the link went quiet.
  ASSERT_GT(damping_time, 0.0);
  EXPECT_GT(session.truth().state.velocity_world.x(), 0.5);
  EXPECT_EQ(session.controller().stats().fault, safety::SafetyFault::kCommLost);
  EXPECT_NE(session.controller().stats().fault_detail.find("comm_timeout"), std::string::npos);
  // Damped on the first tick whose state age exceeds the timeout.
  EXPECT_GT(damping_time - last_valid, timeout);
  EXPECT_LE(damping_time - last_valid, timeout + dt + 1e-9);
  EXPECT_TRUE(isDamping(session.command(), session.config().safety.damping_kd));
}

// The gyro reads NaN for the first 0.6 s (a sensor still booting); the start is requested
// at once. The robot stays passive, without a fault, and stands up once the sensors have
// been sane for start_samples samples in a row.
TEST(SafetyLayer, AStartRequestedBeforeTheSensorsAreSaneWaitsForThem) {
  const double fault_end = 0.6;
  robot::MujocoRobotConfig rc;  // Go1-like sensors and command delay
  rc.scene_path = test::flatScene();
  robot::SensorFault nan_gyro;
  nan_gyro.kind = robot::SensorFault::Kind::kNonFiniteImu;
  nan_gyro.start = 0.0;
  nan_gyro.duration = fault_end;
  rc.sensor_faults.push_back(nan_gyro);
  robot::MujocoRobot robot(rc);
  auto model = std::make_shared<model::RobotModel>(test::go1Model());
  const control::ControllerConfig config;
  control::LocomotionController controller(config, model,
                                           std::make_unique<estimation::LinearKalmanFilter>(*model, config.kalman),
                                           control::makeMpcRunner({.name = "cmpc"}, config));
  controller.requestStart();
  const double dt = config.control_dt;
  double stand_up_start = -1.0;
  for (int k = 0; k * dt < fault_end + config.stand_up.duration + 1.0; ++k) {
    const SensorData s = robot.read();
    const LowCommand cmd = controller.tick(s);
    robot.write(cmd);
    robot.step(dt);
    if (controller.mode() == Mode::kStandUp && stand_up_start < 0.0) stand_up_start = s.time;
    if (s.time < fault_end) {
      ASSERT_EQ(controller.mode(), Mode::kPassive) << "t " << s.time;
      ASSERT_FALSE(controller.sensorsVerified());
    }
    ASSERT_FALSE(controller.stats().tripped()) << "t " << s.time << ": " << controller.stats().fault_detail;
  }
  // The first sane sample is the first one at or after the fault's end; the stand-up
  // starts on the start_samples-th sane sample.
  const double first_sane = std::ceil(fault_end / dt - 1e-9) * dt;
  EXPECT_NEAR(stand_up_start, first_sane + (config.safety.start_samples - 1) * dt, 1e-9);
  EXPECT_GT(controller.stats().count(safety::SensorIssue::kNonFinite), 250);
  // ... and it then stood up: the trunk at standing height, level.
  EXPECT_EQ(controller.mode(), Mode::kStand);
  const robot::GroundTruth truth = robot.groundTruth();
  EXPECT_GT(truth.state.position_world.z(), 0.25);
  EXPECT_LT(std::abs(truth.state.velocity_world.z()), 0.05);
}

// An MPC solver that answers every problem at once (for the runner's thread plumbing).
class InstantSolver final : public mpc::MpcSolver {
 public:
  std::string name() const override { return "instant"; }
  void setProblem(const mpc::MpcProblem& p) override {
    solution_.time = p.time;
    solution_.dt = 0.025;
  }
  mpc::MpcStatus iterate() override {
    solution_.status = mpc::MpcStatus::kOk;
    solution_.forces_world.assign(4, Vec12::Zero());
    return solution_.status;
  }
  const mpc::MpcSolution& solution() const override { return solution_; }

 private:
  mpc::MpcSolution solution_;
};

// Drops CAP_SYS_NICE from the calling thread (capset acts on one thread; threads it then
// creates inherit the reduced set). False if the system refuses.
bool dropSysNiceOnThisThread() {
  __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2]{};
  if (syscall(SYS_capget, &header, data) != 0) return false;
  data[CAP_SYS_NICE / 32].effective &= ~(1u << (CAP_SYS_NICE % 32));
  data[CAP_SYS_NICE / 32].permitted &= ~(1u << (CAP_SYS_NICE % 32));
  return syscall(SYS_capset, &header, data) == 0;
}

TEST(SafetyLayer, RefusedMpcThreadPriorityIsReportedAndTheThreadKeepsSolving) {
  std::string thread_error;
  bool solved = false;
  std::thread owner([&] {
    dropSysNiceOnThisThread();
    mpc::MpcRunnerConfig c;
    c.realtime = true;
    c.schedule = mpc::MpcSchedule::kAsFastAsPossible;
    c.thread_priority = 80;
    mpc::MpcRunner runner(std::make_unique<InstantSolver>(), c);
    thread_error = runner.threadError();
    mpc::MpcProblem problem;
    problem.time = 1.0;
    runner.submit(problem);
    for (int k = 0; k < 2000 && !solved; ++k) {
      solved = runner.usableSolution(1.0) != nullptr;
      if (!solved) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  owner.join();
  EXPECT_TRUE(solved);
  if (thread_error.empty()) GTEST_SKIP() << "SCHED_FIFO 80 is permitted here without CAP_SYS_NICE (rtprio limit)";
  EXPECT_NE(thread_error.find("not permitted"), std::string::npos) << thread_error;
  EXPECT_NE(thread_error.find("MPC thread"), std::string::npos) << thread_error;
}

TEST(SafetyLayer, BadMpcThreadSchedulingIsRejectedAtConstruction) {
  mpc::MpcRunnerConfig c;
  c.realtime = true;
  c.thread_priority = 100;
  EXPECT_THROW(mpc::MpcRunner(std::make_unique<InstantSolver>(), c), std::invalid_argument);
  c.thread_priority = 0;
  c.thread_cpu = -2;
  EXPECT_THROW(mpc::MpcRunner(std::make_unique<InstantSolver>(), c), std::invalid_argument);
}

}  // namespace
}  // namespace quietstep
