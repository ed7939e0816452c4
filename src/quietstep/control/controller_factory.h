#pragma once
// The one place that builds a locomotion controller, for every front end: the simulator
// (sim/session.h, also behind the live viewer and the experiments) and the Go1
// (hardware/robot_run.h). It decides each MPC strategy's default profile, loads the profile, and
// wires the robot model, the state estimator and the MPC with its schedule:
//   cmpc-fixed (alias cmpc): convex MPC, dense condensed QP, fixed rate (the MIT code)
//   cmpc-fast:               convex MPC, stage-structured QP, as fast as possible
//   nmpc:                    SO(3) real-time-iteration SQP NMPC, as fast as possible
#include <memory>
#include <string>
#include <vector>

#include "quietstep/control/controller_config.h"
#include "quietstep/control/locomotion_controller.h"
#include "quietstep/estimation/state_estimator.h"
#include "quietstep/mpc/mpc_runner.h"

namespace quietstep::control {

// Which controller to build and how to run its MPC.
struct ControllerSpec {
  std::string name = "nmpc";  // MPC strategy (mpcSolverNames())
  // Controller YAML on the embedded defaults: "" = the strategy's default profile (defaultProfile),
  // kEmbeddedProfile = the embedded defaults themselves. Relative paths are the project's.
  std::string profile{};
  std::string overrides{};           // YAML text applied after the profile (e.g. one swing time)
  std::string robot_model{};         // the controller's MJCF; "" = models/go1/go1.xml
  std::string estimator = "kalman";  // kalman | ground-truth (simulation only: the simulator's state)
  bool realtime = false;             // the MPC on its own thread (else lock-step, deterministic)
  int mpc_thread_priority = 0;       // real-time: SCHED_FIFO priority of the MPC thread (0: normal)
  int mpc_thread_cpu = -1;           // real-time: pin the MPC thread to this CPU (-1: no pinning)
};

// The profile name for "the embedded defaults, no file" (config/cmpc.yaml lists them).
inline constexpr const char* kEmbeddedProfile = "embedded";

// Known strategy names, for --help and error messages.
std::vector<std::string> mpcSolverNames();
// The profile a strategy walks with when none is named: config/quiet.yaml (the paper's quiet
// profile) for nmpc, the embedded defaults (the convex-MPC baseline) for the convex MPCs.
std::string defaultProfile(const std::string& name);
// The effective configuration of `spec`: its profile (or the default one) and its overrides on
// the embedded defaults; throws ConfigError naming the file or key, std::invalid_argument on an
// unknown strategy.
ControllerConfig loadControllerProfile(const ControllerSpec& spec);

// Throws std::invalid_argument listing the known names when `name` is unknown.
std::unique_ptr<mpc::MpcSolver> makeMpcSolver(const std::string& name, const ControllerConfig& config);
// The solver with its runner (schedule, latency model, lock-step or real-time thread).
std::unique_ptr<mpc::MpcRunner> makeMpcRunner(const ControllerSpec& spec, const ControllerConfig& config);
// The controller of `spec` with `config` (loadControllerProfile(spec) or a variant of it).
// `truth` feeds the ground-truth estimator (required for it; ignored by the Kalman filter).
std::unique_ptr<LocomotionController> makeController(const ControllerSpec& spec, const ControllerConfig& config,
                                                     estimation::GroundTruthEstimator::TruthSource truth = {});

}  // namespace quietstep::control
