// Tests of the simulated Go1 on the flat scene: loading and its errors, sensors against
// ground truth, the Unitree motor law with saturation, the command delay, rejected
// commands, external forces and force fields (checked against the momentum they must
// add to the free-flying robot), sensor-model statistics, and the weight on the feet. The sensor-model, motor-model and
// model-mismatch pieces have their own tests (test_sensor_model.cpp, test_model_mismatch.cpp).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "quietstep/robot/mujoco_robot.h"
#include "support/test_paths.h"

namespace quietstep::robot {
namespace {

constexpr double kDt = 0.001;
constexpr double kHipThighTorqueLimit = 23.7;  // N m, Go1 hip and thigh motors
constexpr double kCalfTorqueLimit = 35.55;     // N m, Go1 knee motor
const Vec3 kLyingJoints(0.0, 1.25, -2.7);      // the scene's "lying" keyframe, per leg
const Vec3 kStandJoints(0.0, 0.8, -1.6);       // the scene's "stand" keyframe, per leg

// The physics tests use exact sensors, no delay and the fixed torque limit only.
MujocoRobotConfig sceneConfig(const std::string& keyframe = "lying") {
  MujocoRobotConfig c = MujocoRobotConfig::ideal(test::flatScene(), keyframe);
  c.physics_dt = kDt;
  return c;
}

Vec12 perLeg(const Vec3& leg) {
  Vec12 q;
  q << leg, leg, leg, leg;
  return q;
}

double torqueLimit(int joint) { return joint % 3 == 2 ? kCalfTorqueLimit : kHipThighTorqueLimit; }

// Runs `f`, expects a std::runtime_error and returns its message.
std::string runtimeErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected std::runtime_error";
  return "";
}

#define EXPECT_RUNTIME_ERROR_NAMING(statement, text)                                             \
  do {                                                                                           \
    const std::string message_ = runtimeErrorOf([&] { statement; });                             \
    EXPECT_NE(message_.find(text), std::string::npos) << "message '" << message_ << "' lacks '" \
                                                      << (text) << "'";                          \
  } while (false)

int dofOf(const MujocoRobot& robot, const std::string& joint) {
  const mjModel* m = robot.mujocoModel();
  const int j = mj_name2id(m, mjOBJ_JOINT, joint.c_str());
  EXPECT_GE(j, 0) << joint;
  return m->jnt_dofadr[j];
}

// Total linear momentum: the rows of M q_dot for the free joint's translation.
Vec3 linearMomentum(MujocoRobot& robot) {
  const mjModel* m = robot.mujocoModel();
  mjData* d = robot.mujocoData();
  std::vector<mjtNum> Mv(m->nv);
  mj_mulM(m, d, Mv.data(), d->qvel);
  return Vec3(Mv[0], Mv[1], Mv[2]);
}

// Total angular momentum about the robot's centre of mass, summed body by body.
Vec3 angularMomentumAboutCom(MujocoRobot& robot, int root_body) {
  const mjModel* m = robot.mujocoModel();
  mjData* d = robot.mujocoData();
  const Vec3 c(d->subtree_com + 3 * root_body);
  Vec3 L = Vec3::Zero();
  for (int b = 1; b < m->nbody; ++b) {
    mjtNum vel[6];  // (angular, linear) of the body's inertial frame, world axes
    mj_objectVelocity(m, d, mjOBJ_BODY, b, vel, 0);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->ximat + 9 * b);
    const Mat3 inertia_world = R * Vec3(m->body_inertia + 3 * b).asDiagonal() * R.transpose();
    const Vec3 x(d->xipos + 3 * b);
    L += inertia_world * Vec3(vel[0], vel[1], vel[2]) + m->body_mass[b] * (x - c).cross(Vec3(vel[3], vel[4], vel[5]));
  }
  return L;
}

// Puts the robot at rest `height` above the floor (1 m: free flight for ~0.4 s), where
// only gravity and the applied forces change the momentum.
void liftIntoTheAir(MujocoRobot& robot, double height = 1.0) {
  const mjModel* m = robot.mujocoModel();
  mjData* d = robot.mujocoData();
  d->qpos[2] = height;
  mju_zero(d->qvel, m->nv);
  mj_forward(m, d);
}

LowCommand limp() { return LowCommand::damping(0.0); }

LowCommand holdJoints(const Vec12& q, double kp, double kd) {
  LowCommand c;
  for (int i = 0; i < kNumJoints; ++i) {
    c.joints[i].q_des = q[i];
    c.joints[i].qd_des = 0.0;
    c.joints[i].kp = kp;
    c.joints[i].kd = kd;
  }
  return c;
}

// ---- Loading ----

TEST(MujocoRobotLoad, StartsFromTheLyingKeyframe) {
  MujocoRobot robot(sceneConfig("lying"));
  const GroundTruth g = robot.groundTruth();
  EXPECT_EQ(robot.time(), 0.0);
  EXPECT_EQ(robot.physicsDt(), kDt);
  EXPECT_TRUE(g.state.position_world.isApprox(Vec3(0, 0, 0.11), 1e-12));
  EXPECT_LT(g.state.orientation.angularDistance(Quat::Identity()), 1e-12);
  EXPECT_TRUE(g.state.q.isApprox(perLeg(kLyingJoints), 1e-12)) << g.state.q.transpose();
  EXPECT_TRUE(g.state.qd.isZero(0.0));
  EXPECT_TRUE(robot.read().q.isApprox(perLeg(kLyingJoints), 1e-12));
}

TEST(MujocoRobotLoad, StartsFromTheStandKeyframe) {
  MujocoRobot robot(sceneConfig("stand"));
  const GroundTruth g = robot.groundTruth();
  EXPECT_TRUE(g.state.position_world.isApprox(Vec3(0, 0, 0.337), 1e-12));
  EXPECT_TRUE(g.state.q.isApprox(perLeg(kStandJoints), 1e-12)) << g.state.q.transpose();
  // The feet are below the trunk, the front ones ahead of the rear ones.
  for (Leg leg : kAllLegs) EXPECT_LT(g.foot_position_world[legIndex(leg)].z(), 0.1) << legName(leg);
  EXPECT_GT(g.foot_position_world[legIndex(Leg::FR)].x(), g.foot_position_world[legIndex(Leg::RR)].x());
  EXPECT_GT(g.foot_position_world[legIndex(Leg::FL)].y(), g.foot_position_world[legIndex(Leg::FR)].y());
}

// The geared rotor inertia per joint is the model's armature: 0.000111842 N^2 with N = 6.33 for the
// hip and thigh and 9.5 for the knee (models/go1/go1.xml, rounded there to 0.0045 and 0.010).
TEST(MujocoRobotLoad, RotorInertiaIsTheArmatureOfEachJoint) {
  MujocoRobot robot(sceneConfig("stand"));
  const Vec12 inertia = robot.rotorInertia();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_DOUBLE_EQ(inertia[3 * leg + 0], 0.0045);
    EXPECT_DOUBLE_EQ(inertia[3 * leg + 1], 0.0045);
    EXPECT_DOUBLE_EQ(inertia[3 * leg + 2], 0.010);
  }
}

TEST(MujocoRobotLoad, EmptyKeyframeIsTheModelDefault) {
  MujocoRobot robot(sceneConfig(""));
  const GroundTruth g = robot.groundTruth();
  EXPECT_TRUE(g.state.position_world.isApprox(Vec3(0, 0, 0.30), 1e-12));  // the trunk body's pos
  EXPECT_TRUE(g.state.q.isZero(0.0));
}

TEST(MujocoRobotLoad, MissingSceneFileNamesTheFile) {
  MujocoRobotConfig c = sceneConfig();
  c.scene_path = test::flatScene() + ".missing.xml";
  EXPECT_RUNTIME_ERROR_NAMING(MujocoRobot robot(c), c.scene_path);
}

TEST(MujocoRobotLoad, MissingKeyframeIsNamed) {
  MujocoRobotConfig c = sceneConfig("backflip");
  const std::string message = runtimeErrorOf([&] { MujocoRobot robot(c); });
  EXPECT_NE(message.find("keyframe"), std::string::npos) << message;
  EXPECT_NE(message.find("backflip"), std::string::npos) << message;
}

TEST(MujocoRobotLoad, BadTimingSettingsAreNamed) {
  for (double dt : {0.0, -0.001, 0.02, std::numeric_limits<double>::quiet_NaN()}) {
    MujocoRobotConfig c = sceneConfig();
    c.physics_dt = dt;
    EXPECT_RUNTIME_ERROR_NAMING(MujocoRobot robot(c), "physics_dt");
  }
  for (double delay : {-0.001, 0.5, std::numeric_limits<double>::quiet_NaN()}) {
    MujocoRobotConfig c = sceneConfig();
    c.command_delay = delay;
    EXPECT_RUNTIME_ERROR_NAMING(MujocoRobot robot(c), "command_delay");
  }
}

TEST(MujocoRobotLoad, PhysicsDtIsTheModelTimestep) {
  MujocoRobotConfig c = sceneConfig();
  c.physics_dt = 0.002;
  MujocoRobot robot(c);
  EXPECT_EQ(robot.mujocoModel()->opt.timestep, 0.002);
  robot.step(0.1);
  EXPECT_NEAR(robot.time(), 0.1, 1e-12);
}

// ---- Sensors against ground truth ----

TEST(MujocoRobotSensors, ReadEqualsGroundTruthWithoutNoise) {
  // From "stand" with limp joints the robot collapses: everything moves.
  MujocoRobot robot(sceneConfig("stand"));
  robot.write(limp());
  double max_omega = 0.0, max_qd = 0.0;
  for (int k = 0; k < 15; ++k) {
    robot.step(0.01);
    const SensorData s = robot.read();
    const GroundTruth g = robot.groundTruth();
    EXPECT_EQ(s.time, g.time);
    EXPECT_EQ(s.q, g.state.q);
    EXPECT_EQ(s.qd, g.state.qd);
    // The IMU site is axis-aligned with the trunk, so it reads the trunk's orientation and rate.
    EXPECT_LT(s.imu_orientation.angularDistance(g.state.orientation), 1e-9) << "t = " << g.time;
    EXPECT_LT((s.imu_gyro_body - g.state.omega_body).norm(), 1e-9) << "t = " << g.time;
    max_omega = std::max(max_omega, g.state.omega_body.norm());
    max_qd = std::max(max_qd, g.state.qd.norm());
  }
  EXPECT_GT(max_omega, 1e-3) << "the trunk never rotated: the gyro comparison proves nothing";
  EXPECT_GT(max_qd, 0.1) << "the joints never moved";
}

TEST(MujocoRobotSensors, AccelerometerReadsGravityUpWhenLyingStill) {
  MujocoRobot robot(sceneConfig("lying"));
  robot.write(LowCommand::damping(1.0));
  robot.step(1.0);
  const GroundTruth g = robot.groundTruth();
  // Limp legs keep creeping slowly (mm/s) under the weight: still enough for the IMU.
  ASSERT_LT(g.state.velocity_world.norm(), 1e-2) << "not settled";
  ASSERT_LT(g.state.omega_body.norm(), 5e-2) << "not settled";
  const double gravity = -robot.mujocoModel()->opt.gravity[2];
  EXPECT_NEAR(gravity, 9.81, 1e-9);
  const Vec3 accel = robot.read().imu_accel_body;
  // At rest the specific force is the support force: +g up, seen in the body frame.
  const Vec3 expected = g.state.rotation().transpose() * Vec3(0, 0, gravity);
  EXPECT_LT((accel - expected).norm(), 0.05) << "accel " << accel.transpose();
  EXPECT_NEAR(accel.z(), gravity, 0.1);
}

// ---- Motor law ----

TEST(MujocoRobotMotors, AppliedTorqueFollowsTheMotorLawOfTheLastPhysicsStep) {
  MujocoRobot robot(sceneConfig("lying"));
  robot.step(0.2);
  const int j = jointIndex(Leg::FR, JointRole::Thigh);
  const int dof = dofOf(robot, "FR_thigh_joint");
  LowCommand c;  // all other joints: no terms, zero torque
  c.joints[j].q_des = robot.groundTruth().state.q[j] - 0.4;
  c.joints[j].qd_des = 0.5;
  c.joints[j].kp = 20.0;
  c.joints[j].kd = 0.8;
  c.joints[j].tau_ff = 0.3;
  robot.write(c);
  double max_qd = 0.0;
  for (int k = 0; k < 60; ++k) {
    // The motors see the state at the start of the physics step.
    const GroundTruth before = robot.groundTruth();
    robot.step(kDt);
    const double expected = 0.3 + 20.0 * (c.joints[j].q_des - before.state.q[j]) + 0.8 * (0.5 - before.state.qd[j]);
    ASSERT_LT(std::abs(expected), kHipThighTorqueLimit) << "the test meant to stay below saturation";
    const SensorData s = robot.read();
    EXPECT_NEAR(s.tau_est[j], expected, 1e-9) << "step " << k;
    // And that is the torque MuJoCo applied to the joint.
    EXPECT_NEAR(robot.mujocoData()->qfrc_actuator[dof], expected, 1e-9) << "step " << k;
    for (int i = 0; i < kNumJoints; ++i) {
      if (i != j) {
        EXPECT_EQ(s.tau_est[i], 0.0) << "joint " << i;
      }
    }
    max_qd = std::max(max_qd, std::abs(before.state.qd[j]));
  }
  EXPECT_GT(max_qd, 0.05) << "the joint never moved: the kd term was not exercised";
}

TEST(MujocoRobotMotors, TorqueSaturatesAtTheJointLimit) {
  MujocoRobot robot(sceneConfig("lying"));
  for (int j = 0; j < kNumJoints; ++j) {
    for (double sign : {1.0, -1.0}) {
      LowCommand c;
      c.joints[j].tau_ff = sign * 1000.0;
      robot.write(c);
      robot.step(kDt);
      const SensorData s = robot.read();
      EXPECT_EQ(s.tau_est[j], sign * torqueLimit(j)) << "joint " << j;
      for (int i = 0; i < kNumJoints; ++i) {
        if (i != j) {
          EXPECT_EQ(s.tau_est[i], 0.0) << "joint " << i << " while commanding " << j;
        }
      }
    }
  }
  // Saturation also applies when the PD term is the large one.
  const int calf = jointIndex(Leg::RL, JointRole::Calf);
  LowCommand c;
  c.joints[calf].q_des = robot.groundTruth().state.q[calf] + 1.0;
  c.joints[calf].kp = 1000.0;
  robot.write(c);
  robot.step(kDt);
  EXPECT_EQ(robot.read().tau_est[calf], kCalfTorqueLimit);
  // Just below the limit passes unchanged.
  LowCommand below;
  below.joints[0].tau_ff = -0.99 * kHipThighTorqueLimit;
  robot.write(below);
  robot.step(kDt);
  EXPECT_EQ(robot.read().tau_est[0], -0.99 * kHipThighTorqueLimit);
}

TEST(MujocoRobotMotors, InitialCommandIsLimp) {
  MujocoRobot robot(sceneConfig("stand"));
  robot.step(0.02);
  EXPECT_TRUE(robot.read().tau_est.isZero(0.0));
}

// A command with tau_ff = value on joint `j`.
LowCommand feedForward(int j, double value) {
  LowCommand c;
  c.joints[j].tau_ff = value;
  return c;
}

TEST(MujocoRobotMotors, CommandDelay) {
  MujocoRobotConfig config = sceneConfig("lying");
  config.command_delay = 0.01;  // 10 physics steps
  MujocoRobot robot(config);
  const int j = jointIndex(Leg::FL, JointRole::Calf);
  // Steps the robot n single steps and returns tau_est[j] after each.
  auto torques = [&](int n) {
    std::vector<double> out;
    for (int k = 0; k < n; ++k) {
      robot.step(kDt);
      out.push_back(robot.read().tau_est[j]);
    }
    return out;
  };
  robot.write(feedForward(j, 1.0));
  std::vector<double> seen = torques(15);
  for (int k = 0; k < 15; ++k) {
    // Steps starting at t < 0.01 still run the initial (limp) command.
    EXPECT_EQ(seen[k], k < 10 ? 0.0 : 1.0) << "step starting at " << k * kDt;
  }
  robot.step(0.035);  // t = 0.05
  const double t_write = robot.time();
  robot.write(feedForward(j, 2.0));
  seen = torques(2);
  robot.write(feedForward(j, 3.0));  // two commands in flight, 2 ms apart
  const std::vector<double> rest = torques(13);
  seen.insert(seen.end(), rest.begin(), rest.end());
  for (int k = 0; k < 15; ++k) {
    const double expected = k < 10 ? 1.0 : (k < 12 ? 2.0 : 3.0);
    EXPECT_EQ(seen[k], expected) << "step starting at " << t_write + k * kDt << ", command written at " << t_write;
  }
}

TEST(MujocoRobotMotors, ZeroDelayAppliesOnTheNextStep) {
  MujocoRobot robot(sceneConfig("lying"));
  robot.step(0.01);
  robot.write(feedForward(4, -2.0));
  robot.step(kDt);
  EXPECT_EQ(robot.read().tau_est[4], -2.0);
}

TEST(MujocoRobotMotors, NonFiniteCommandBecomesDampingAndIsCounted) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  // Break each field in turn: each must be caught.
  const std::vector<std::function<void(JointCommand&)>> breakers = {
      [&](JointCommand& jc) { jc.q_des = nan; }, [&](JointCommand& jc) { jc.qd_des = nan; },
      [&](JointCommand& jc) { jc.tau_ff = inf; }, [&](JointCommand& jc) { jc.kp = -inf; },
      [&](JointCommand& jc) { jc.kd = nan; }};
  MujocoRobot robot(sceneConfig("stand"));
  robot.write(limp());
  robot.step(0.1);  // collapsing: the joints move
  EXPECT_EQ(robot.rejectedCommands(), 0);
  int expected_rejected = 0;
  for (const auto& breakCommand : breakers) {
    LowCommand c = holdJoints(robot.groundTruth().state.q + Vec12::Constant(0.3), 30.0, 1.0);
    for (auto& jc : c.joints) jc.tau_ff = 2.0;
    breakCommand(c.joints[5]);
    robot.write(c);
    EXPECT_EQ(robot.rejectedCommands(), ++expected_rejected);
    const Vec12 qd = robot.groundTruth().state.qd;
    robot.step(kDt);
    const Vec12 tau = robot.read().tau_est;
    ASSERT_TRUE(tau.allFinite());
    ASSERT_GT(qd.norm(), 0.05) << "the joints must move to tell damping from zero torque";
    // Pure damping on every joint, tau = -kd qd with one kd > 0: no PD, no feed-forward.
    const double kd = -tau.dot(qd) / qd.squaredNorm();
    EXPECT_GT(kd, 0.0);
    for (int i = 0; i < kNumJoints; ++i) EXPECT_NEAR(tau[i], -kd * qd[i], 1e-9) << "joint " << i;
  }
  // A finite command afterwards is accepted and applied.
  robot.write(feedForward(1, 1.5));
  EXPECT_EQ(robot.rejectedCommands(), expected_rejected);
  robot.step(kDt);
  EXPECT_EQ(robot.read().tau_est[1], 1.5);
}

// ---- External forces ----

TEST(MujocoRobotForces, ConstantForceAddsExactlyItsImpulseInFreeFlight) {
  MujocoRobot robot(sceneConfig("stand"));
  liftIntoTheAir(robot);
  ExternalForce f;
  f.body = "trunk";
  f.point_body = Vec3(0.1, 0.0, 0.05);
  f.force_world = Vec3(20.0, -10.0, 0.0);
  f.start = 0.05;
  f.duration = 0.1;
  robot.addExternalForce(f);
  const Vec3 impulse = f.force_world * f.duration;

  // Momentum is not conserved to round-off by the time stepping of a rotating multibody
  // (~1e-5 here), but one physics step of force more or less would be 1e-2.
  const double tol = 1e-3 * impulse.norm();
  robot.step(0.049);
  // Before the window: no horizontal momentum (gravity is vertical, joints are internal).
  EXPECT_LT(linearMomentum(robot).head<2>().norm(), 1e-9);
  robot.step(0.001);  // the step starting at 0.049 is still outside
  EXPECT_LT(linearMomentum(robot).head<2>().norm(), 1e-9);
  robot.step(0.1);  // [0.05, 0.15): the whole window
  EXPECT_LT((linearMomentum(robot).head<2>() - impulse.head<2>()).norm(), tol)
      << "momentum " << linearMomentum(robot).transpose() << ", impulse " << impulse.transpose();
  robot.step(0.1);  // after the window: nothing more
  EXPECT_LT((linearMomentum(robot).head<2>() - impulse.head<2>()).norm(), tol);
  ASSERT_FALSE(robot.groundTruth().non_foot_contact);
  for (double fz : robot.groundTruth().foot_normal_force) ASSERT_EQ(fz, 0.0) << "touched the floor";
}

// The window [start, start + duration) holds exactly duration / dt physics steps, also
// late in a run where the accumulated simulation time is off by a few ulp.
TEST(MujocoRobotForces, WindowHoldsExactlyItsNumberOfSteps) {
  struct Window {
    double start, duration;
  };
  for (const Window w : {Window{0.05, 0.1}, Window{0.3, 0.05}, Window{0.812, 0.196}, Window{0.84, 0.17},
                         Window{0.833, 0.183}}) {
    MujocoRobot robot(sceneConfig("stand"));
    liftIntoTheAir(robot, 10.0);  // 1.3 s of free flight
    ExternalForce f;
    f.force_world = Vec3(10.0, 0.0, 0.0);
    f.start = w.start;
    f.duration = w.duration;
    robot.addExternalForce(f);
    robot.step(w.start + w.duration + 0.02);
    ASSERT_FALSE(robot.groundTruth().non_foot_contact);
    // Each step of the window adds F dt of momentum.
    const double steps = linearMomentum(robot).x() / (f.force_world.x() * kDt);
    EXPECT_NEAR(steps, w.duration / kDt, 0.1) << "window [" << w.start << ", " << w.start + w.duration << ")";
  }
}

TEST(MujocoRobotForces, ForceAtAPointAddsItsMomentAboutTheCom) {
  MujocoRobot robot(sceneConfig("stand"));
  liftIntoTheAir(robot);
  const int trunk = mj_name2id(robot.mujocoModel(), mjOBJ_BODY, "trunk");
  ExternalForce f;
  f.point_body = Vec3(0.2, 0.03, 0.05);  // ahead of the COM: a lateral push yaws the body
  f.force_world = Vec3(0.0, 10.0, 5.0);
  f.start = 0.01;
  f.duration = 0.02;  // short: the lever arm barely changes
  robot.addExternalForce(f);
  robot.step(0.01);
  EXPECT_LT(angularMomentumAboutCom(robot, trunk).norm(), 1e-9);
  const mjData* d = robot.mujocoData();
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * trunk);
  const Vec3 point_world = Vec3(d->xpos + 3 * trunk) + R * f.point_body;
  const Vec3 com(d->subtree_com + 3 * trunk);
  const Vec3 expected = (point_world - com).cross(f.force_world) * f.duration;
  robot.step(0.02);
  const Vec3 L = angularMomentumAboutCom(robot, trunk);
  EXPECT_LT((L - expected).norm(), 0.03 * expected.norm()) << "L " << L.transpose() << ", expected "
                                                           << expected.transpose();
}

TEST(MujocoRobotForces, NothingHappensOutsideTheWindow) {
  // Two identical robots on the floor; one gets a strong upward push during [0.3, 0.35).
  MujocoRobot pushed(sceneConfig("lying"));
  MujocoRobot reference(sceneConfig("lying"));
  ExternalForce f;
  f.force_world = Vec3(0.0, 0.0, 400.0);
  f.start = 0.3;
  f.duration = 0.05;
  pushed.addExternalForce(f);
  ExternalForce never = f;  // starts after the end of the test
  never.start = 5.0;
  reference.addExternalForce(never);
  for (MujocoRobot* r : {&pushed, &reference}) r->write(LowCommand::damping(1.0));
  for (int k = 0; k < 300; ++k) {
    pushed.step(kDt);
    reference.step(kDt);
    ASSERT_EQ(pushed.groundTruth().state.position_world, reference.groundTruth().state.position_world)
        << "differs before the window, t = " << pushed.time();
    ASSERT_EQ(pushed.groundTruth().state.q, reference.groundTruth().state.q);
  }
  pushed.step(0.05);
  reference.step(0.05);
  const GroundTruth a = pushed.groundTruth(), b = reference.groundTruth();
  // Net upward force 400 N - weight for 0.05 s: the trunk is lifted and rising.
  EXPECT_GT(a.state.velocity_world.z() - b.state.velocity_world.z(), 0.5);
  EXPECT_GT(a.state.position_world.z() - b.state.position_world.z(), 0.01);
}

TEST(MujocoRobotForces, BadExternalForcesAreRejected) {
  MujocoRobot robot(sceneConfig());
  ExternalForce f;
  f.body = "tail";
  EXPECT_RUNTIME_ERROR_NAMING(robot.addExternalForce(f), "tail");
  f.body = "trunk";
  f.force_world = Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  EXPECT_THROW(robot.addExternalForce(f), std::runtime_error);
  f.force_world = Vec3::Zero();
  f.duration = -1.0;
  EXPECT_THROW(robot.addExternalForce(f), std::runtime_error);
  EXPECT_RUNTIME_ERROR_NAMING(robot.addForceField("tail", Vec3::Zero(), [](const GroundTruth&) { return Vec3(); }),
                              "tail");
}

TEST(MujocoRobotForces, ForceFieldIsEvaluatedEveryPhysicsStepOnTheCurrentState) {
  MujocoRobot robot(sceneConfig("stand"));
  liftIntoTheAir(robot);
  std::vector<GroundTruth> seen;
  const Vec3 force(0.0, 15.0, 0.0);
  robot.addForceField("trunk", Vec3::Zero(), [&](const GroundTruth& g) {
    seen.push_back(g);
    return force;
  });
  for (int k = 0; k < 50; ++k) {
    const GroundTruth before = robot.groundTruth();
    robot.step(kDt);
    ASSERT_EQ(seen.size(), static_cast<size_t>(k + 1));
    EXPECT_EQ(seen.back().time, before.time);
    EXPECT_EQ(seen.back().state.position_world, before.state.position_world);
    EXPECT_EQ(seen.back().state.velocity_world, before.state.velocity_world);
  }
  robot.step(0.05);
  EXPECT_EQ(seen.size(), 100u);
  // Applied at every step: the impulse of 100 steps (one step more or less: 1 %; the
  // time stepping of the rotating body adds ~1e-6 relative).
  const Vec3 p = linearMomentum(robot);
  EXPECT_NEAR(p.y(), force.y() * 100 * kDt, 1e-3 * force.y() * 100 * kDt);
  EXPECT_NEAR(p.x(), 0.0, 1e-3 * force.y() * 100 * kDt);
}

TEST(MujocoRobotForces, NonFiniteForceFieldOutputIsIgnored) {
  MujocoRobot robot(sceneConfig("stand"));
  liftIntoTheAir(robot);
  robot.addForceField("trunk", Vec3::Zero(), [](const GroundTruth&) {
    return Vec3(std::numeric_limits<double>::quiet_NaN(), 1e3, 0.0);
  });
  robot.step(0.05);
  const GroundTruth g = robot.groundTruth();
  EXPECT_TRUE(g.state.position_world.allFinite());
  EXPECT_LT(linearMomentum(robot).head<2>().norm(), 1e-9);
}

// ---- Sensor model inside the robot ----

SensorModelConfig someNoise() {
  SensorModelConfig n = SensorModelConfig::ideal();
  n.gyro_noise = 0.02;
  n.accel_noise = 0.1;
  n.joint_pos_noise = 0.002;
  n.joint_vel_noise = 0.05;
  n.foot_force_noise = 3.0;
  return n;
}

bool sameReading(const SensorData& a, const SensorData& b) {
  return a.imu_gyro_body == b.imu_gyro_body && a.imu_accel_body == b.imu_accel_body && a.q == b.q && a.qd == b.qd &&
         a.foot_force == b.foot_force && a.imu_orientation.coeffs() == b.imu_orientation.coeffs();
}

TEST(MujocoRobotNoise, SameSeedSameReadingsOtherSeedOtherReadings) {
  MujocoRobotConfig c = sceneConfig("stand");
  c.sensors = someNoise();
  c.seed = 7;
  MujocoRobot a(c), b(c);
  c.seed = 8;
  MujocoRobot other(c);
  for (int k = 0; k < 5; ++k) {
    for (MujocoRobot* r : {&a, &b, &other}) r->step(0.01);
    const SensorData ra = a.read(), rb = b.read(), ro = other.read();
    EXPECT_TRUE(sameReading(ra, rb)) << "read " << k;
    EXPECT_NE(ra.imu_gyro_body, ro.imu_gyro_body) << "read " << k;
    EXPECT_NE(ra.q, ro.q) << "read " << k;
    EXPECT_NE(ra.q, a.groundTruth().state.q) << "no noise was added";
    EXPECT_EQ(a.readExact().q, a.groundTruth().state.q);
  }
}

TEST(MujocoRobotNoise, TheDefaultConfigurationIsRealistic) {
  MujocoRobotConfig c;
  c.scene_path = test::flatScene();
  MujocoRobot robot(c);
  robot.step(0.01);
  EXPECT_GT(c.command_delay, 0.0);
  EXPECT_TRUE(c.motors.torque_speed_limit);
  const SensorData exact = robot.readExact(), real = robot.read();
  EXPECT_NE(exact.imu_gyro_body, real.imu_gyro_body);
  EXPECT_NE(exact.q, real.q);
  EXPECT_NE(exact.qd, real.qd);
}

TEST(MujocoRobotNoise, NoiseDoesNotChangeThePhysics) {
  MujocoRobotConfig c = sceneConfig("stand");
  MujocoRobot exact(c);
  c.sensors = SensorModelConfig{};  // every default imperfection
  MujocoRobot noisy(c);
  for (int k = 0; k < 50; ++k) {
    for (MujocoRobot* r : {&exact, &noisy}) {
      r->read();
      r->step(0.004);
    }
    ASSERT_EQ(exact.groundTruth().state.q, noisy.groundTruth().state.q) << "t = " << exact.time();
    ASSERT_EQ(exact.groundTruth().state.position_world, noisy.groundTruth().state.position_world);
  }
}

struct Stats {
  double mean = 0.0, std = 0.0;
  long n = 0;
};
Stats stats(const std::vector<double>& x) {
  Stats s;
  s.n = static_cast<long>(x.size());
  for (double v : x) s.mean += v;
  s.mean /= static_cast<double>(s.n);
  for (double v : x) s.std += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(s.std / static_cast<double>(s.n - 1));
  return s;
}

TEST(MujocoRobotNoise, StandardDeviationsMatchTheConfiguration) {
  MujocoRobotConfig c = sceneConfig("lying");
  c.sensors = someNoise();
  MujocoRobot robot(c);
  robot.step(0.05);
  const SensorData exact = robot.readExact();
  std::vector<double> gyro, accel, q, qd;
  for (int k = 0; k < 2000; ++k) {  // the state does not change between reads
    const SensorData s = robot.read();
    for (int i = 0; i < 3; ++i) {
      gyro.push_back(s.imu_gyro_body[i] - exact.imu_gyro_body[i]);
      accel.push_back(s.imu_accel_body[i] - exact.imu_accel_body[i]);
    }
    for (int i = 0; i < kNumJoints; ++i) {
      q.push_back(s.q[i] - exact.q[i]);
      qd.push_back(s.qd[i] - exact.qd[i]);
    }
  }
  const SensorModelConfig n = someNoise();
  const std::vector<std::pair<const char*, std::pair<const std::vector<double>*, double>>> channels = {
      {"gyro", {&gyro, n.gyro_noise}},
      {"accel", {&accel, n.accel_noise}},
      {"joint_pos", {&q, n.joint_pos_noise}},
      {"joint_vel", {&qd, n.joint_vel_noise}}};
  for (const auto& [name, channel] : channels) {
    const Stats s = stats(*channel.first);
    const double expected_std = channel.second;
    EXPECT_NEAR(s.std, expected_std, 0.1 * expected_std) << name;
    // Zero mean: within 5 standard errors.
    EXPECT_LT(std::abs(s.mean), 5.0 * expected_std / std::sqrt(static_cast<double>(s.n))) << name;
  }
}

TEST(MujocoRobotNoise, BadSensorSettingsAreNamed) {
  MujocoRobotConfig c = sceneConfig();
  c.sensors.gyro_noise = -1.0;
  EXPECT_RUNTIME_ERROR_NAMING(MujocoRobot robot(c), "gyro_noise");
  c = sceneConfig();
  c.motors.corner_fraction = 1.5;
  EXPECT_RUNTIME_ERROR_NAMING(MujocoRobot robot(c), "corner_fraction");
  c = sceneConfig();
  c.mismatch.payload_mass = 50.0;
  EXPECT_RUNTIME_ERROR_NAMING(MujocoRobot robot(c), "payload_mass");
  c = sceneConfig();
  SensorFault fault;
  fault.leg = 7;
  c.sensor_faults.push_back(fault);
  EXPECT_RUNTIME_ERROR_NAMING(MujocoRobot robot(c), "leg");
}

// ---- Torque-speed limit inside the robot ----

TEST(MujocoRobotMotors, TorqueSpeedLimitCutsMotoringTorqueAtSpeed) {
  // The robot in the air, a hip driven by its full torque: once the hip is faster than
  // the corner speed the motor applies the envelope's reduced torque.
  MujocoRobotConfig c = sceneConfig("stand");
  c.motors.torque_speed_limit = true;
  MujocoRobot robot(c);
  liftIntoTheAir(robot);
  const int j = jointIndex(Leg::FR, JointRole::Hip);
  LowCommand cmd = limp();
  cmd.joints[j].tau_ff = kHipThighTorqueLimit;
  robot.write(cmd);
  const double corner = c.motors.corner_fraction * c.motors.no_load_speed[0];
  int above_corner = 0;
  double least_torque = kHipThighTorqueLimit;
  for (int k = 0; k < 40 && robot.groundTruth().state.q[j] < 0.8; ++k) {
    const double qd = robot.groundTruth().state.qd[j];
    robot.step(kDt);
    const double tau = robot.readExact().tau_est[j];
    const double expected =
        saturateMotorTorque(kHipThighTorqueLimit, qd, kHipThighTorqueLimit, c.motors.no_load_speed[0], c.motors.corner_fraction);
    EXPECT_NEAR(tau, expected, 1e-9) << "step " << k;
    if (qd > corner) {
      ++above_corner;
      EXPECT_LT(tau, kHipThighTorqueLimit) << "step " << k;
      least_torque = std::min(least_torque, tau);
    }
  }
  EXPECT_GT(above_corner, 2) << "the hip never got past the corner speed";
  EXPECT_LT(least_torque, kHipThighTorqueLimit - 2.0) << "the envelope never cut the torque noticeably";
}

// ---- Model mismatch inside the robot ----

TEST(MujocoRobotMismatch, PayloadAddsMassAndTheControllerModelIsUntouched) {
  MujocoRobotConfig c = sceneConfig("stand");
  const double nominal = mj_getTotalmass(MujocoRobot(c).mujocoModel());
  c.mismatch.payload_mass = 2.0;
  MujocoRobot heavy(c);
  EXPECT_NEAR(mj_getTotalmass(heavy.mujocoModel()), nominal + 2.0, 1e-9);
  // The weight on the feet grows by the payload once the robot has settled.
  heavy.write(holdJoints(perLeg(kStandJoints), 80.0, 2.0));
  heavy.step(1.0);
  EXPECT_NEAR(heavy.readExact().foot_force.sum(), (nominal + 2.0) * 9.81, 0.05 * (nominal + 2.0) * 9.81);
}

// ---- Weight on the feet ----

TEST(MujocoRobotContacts, FootForcesCarryTheWeightWhenStanding) {
  MujocoRobot robot(sceneConfig("stand"));
  const double mass = mj_getTotalmass(robot.mujocoModel());
  EXPECT_NEAR(mass, 13.1, 0.01);
  const double weight = mass * 9.81;
  robot.write(holdJoints(perLeg(kStandJoints), 80.0, 2.0));
  robot.step(1.0);
  const GroundTruth g = robot.groundTruth();
  ASSERT_LT(g.state.velocity_world.norm(), 0.01) << "not settled";
  EXPECT_FALSE(g.non_foot_contact);
  double total = 0.0;
  for (Leg leg : kAllLegs) {
    const double fz = g.foot_normal_force[legIndex(leg)];
    EXPECT_GT(fz, 0.1 * weight) << legName(leg) << " carries too little";
    total += fz;
  }
  EXPECT_NEAR(total, weight, 0.02 * weight);
  // The touch sensors see the same load.
  EXPECT_NEAR(robot.read().foot_force.sum(), weight, 0.05 * weight);
}

}  // namespace
}  // namespace quietstep::robot
