#pragma once
// The simulated Go1: MuJoCo 2.2.2 stepping a scene, the Unitree motor law evaluated at
// every physics step with torque saturation, an optional command delay and sensor
// noise, external forces for disturbances, and ground truth for tests and metrics.
#include <array>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "quietstep/common/legs.h"
#include "quietstep/robot/model_mismatch.h"
#include "quietstep/robot/motor_model.h"
#include "quietstep/robot/robot_interface.h"
#include "quietstep/robot/sensor_model.h"
#include "quietstep/robot/touchdown_monitor.h"

struct mjModel_;
struct mjData_;

namespace quietstep::robot {

// Defaults are Go1-like (docs/simulation-realism.md): realistic sensors, a 3 ms command
// delay and the motors' torque-speed limit. `ideal()` switches every imperfection off.
struct MujocoRobotConfig {
  std::string scene_path;             // MJCF scene including the robot
  double physics_dt = 0.001;          // s, also the motor-law rate
  double command_delay = 0.003;       // s, from write() to the motors
  SensorModelConfig sensors;          // noise, biases, quantisation, dead band
  MotorModelConfig motors;            // torque-speed limit
  ModelMismatch mismatch;             // the simulated robot vs the controller's model
  std::vector<SensorFault> sensor_faults;
  unsigned seed = 1;                  // for the sensor model
  std::string initial_keyframe = "lying";  // keyframe of the scene to start from ("" = model default)

  // Exact sensors, no delay, torque limit only: for tests of the physics itself.
  static MujocoRobotConfig ideal(const std::string& scene_path, const std::string& keyframe = "lying");
};

// A force applied at a point of a body during [start, start + duration).
struct ExternalForce {
  std::string body = "trunk";
  Vec3 point_body = Vec3::Zero();   // application point in the body frame
  Vec3 force_world = Vec3::Zero();  // N
  double start = 0.0;               // s, simulation time
  double duration = 0.0;            // s
};

struct GroundTruth {
  double time = 0.0;
  RobotState state;                              // trunk pose and velocities, joints
  std::array<Vec3, kNumLegs> foot_position_world;
  std::array<Vec3, kNumLegs> foot_velocity_world;
  std::array<double, kNumLegs> foot_normal_force{};  // N, summed over the foot's contacts
  bool non_foot_contact = false;                     // trunk or a leg link touches the world
};

class MujocoRobot final : public RobotInterface {
 public:
  // Throws std::runtime_error naming the file on a load failure, or the bad setting.
  explicit MujocoRobot(const MujocoRobotConfig& config);
  ~MujocoRobot() override;
  MujocoRobot(const MujocoRobot&) = delete;
  MujocoRobot& operator=(const MujocoRobot&) = delete;

  // The sensor reading with the configured imperfections and faults.
  SensorData read() override;
  // The exact reading of the MuJoCo sensors (what read() starts from); the accelerometer
  // is the mean over the last step().
  SensorData readExact() const;
  // Non-finite fields make the whole command a damping command (counted).
  void write(const LowCommand& command) override;

  // Advances the simulation by `duration` (a whole number of physics steps).
  void step(double duration);
  void addExternalForce(const ExternalForce& force);
  // The body and body-frame point of a site (e.g. "harness"), to place forces on it.
  ExternalForce forceAtSite(const std::string& site, const Vec3& force_world, double start, double duration) const;
  // A force computed every physics step, e.g. a handler's spring-damper pull.
  using ForceField = std::function<Vec3(const GroundTruth&)>;
  void addForceField(const std::string& body, const Vec3& point_body, ForceField field);

  double time() const;
  double physicsDt() const { return config_.physics_dt; }
  GroundTruth groundTruth() const;
  int rejectedCommands() const { return rejected_commands_; }
  // Every foot touchdown since construction (event.leg in Leg order), for the noise proxy.
  const std::vector<TouchdownEvent>& touchdowns() const { return touchdown_monitor_.events(); }
  // The geared rotor inertia at each joint (the model's armature, kg m^2), Unitree order.
  Vec12 rotorInertia() const;

  const mjModel_* mujocoModel() const { return model_; }
  mjData_* mujocoData() { return data_; }

 private:
  struct TimedCommand {
    double apply_time;
    LowCommand command;
  };
  struct ForceFieldEntry {
    int body;
    Vec3 point_body;
    ForceField field;
  };
  void lookUpIds();
  void physicsStep();
  void applyMotorLaw();
  void applyExternalForces();
  Vec3 pointWorld(int body, const Vec3& point_body) const;
  void addForceAtPoint(int body, const Vec3& point_world, const Vec3& force_world);

  MujocoRobotConfig config_;
  mjModel_* model_ = nullptr;
  mjData_* data_ = nullptr;
  std::deque<TimedCommand> pending_;
  LowCommand active_;
  std::vector<std::pair<int, ExternalForce>> forces_;
  std::vector<ForceFieldEntry> fields_;
  Vec12 applied_torque_ = Vec12::Zero();
  std::optional<Vec3> mean_accel_;  // accelerometer mean over the last step()
  int rejected_commands_ = 0;
  SensorModel sensor_model_;
  TouchdownMonitor touchdown_monitor_;

  // Indices into the model.
  int trunk_body_ = -1;
  std::array<int, kNumJoints> qpos_adr_{}, qvel_adr_{}, actuator_{};
  std::array<int, kNumLegs> foot_geom_{}, foot_site_{}, foot_sensor_{};
  int sensor_quat_ = -1, sensor_gyro_ = -1, sensor_acc_ = -1;
};

}  // namespace quietstep::robot
