#pragma once
// Scenario files (config/scenarios/*.yaml): one simulated experiment as data — the
// controller profile, gait overrides, scene, commanded velocity profile, disturbances
// (constant drag, the handler's leash, pushes, randomised pushes with a seed), model
// mismatch, sensor realism and faults, duration and what counts as a fall. Loading
// validates every key and range (unknown keys are errors) and gives RunOptions.
//
//   name: e1-nmpc
//   controller: nmpc                 # cmpc-fixed | cmpc-fast | nmpc
//   profile: config/quiet.yaml       # controller YAML (default: the controller's, control/controller_factory.h)
//   controller_overrides: {gait: {swing_time: 0.3, stance_time: 0.3}, mpc: {horizon: 20, dt: 0.03}}
//   scene: flat
//   duration: 20                     # s of walking after the start-up
//   stand: false                     # true: stand still for the duration instead of walking
//   command: {vx: 1.2}               # constant, or a profile:
//   # command: [{t: 0, vx: 0.6}, {t: 10, vx: 1.2}]
//   disturbances:
//     drag: {force: 25, angle_deg: 45}
//     leash: {stiffness: 200, damping: 20, rest_length: 0.5, angle_deg: 45, speed: 1.0, max_force: 100}
//     pushes: [{force: [0, 100, 0], start: 10, duration: 0.01}]
//     push: {force: [0, 300, 0], start: 5.05}   # one more push (a sweep sets its fields as axes)
//     random_pushes: {count: 3, min_force: 50, max_force: 100, start: 5, end: 15, duration: 0.01, seed: 7}
//   mismatch: {payload_mass: 2, payload_position: [0, 0, 0.06], trunk_mass_delta: 0, com_offset: [0, 0, 0],
//   foot_friction: 0} sensors: {ideal: false, command_delay: 0.003, seed: 1, estimator: kalman} sensor_faults: [{kind:
//   frozen-imu, start: 3, duration: 1, leg: 0}] failure: {min_height: 0.15, max_tilt: 1.0} terrain: {type: blocks,
//   seed: 3, start: 0.8, length: 4, width: 1.2, count: 25, max_height: 0.05}  # or boxes, slippery (friction)
#include <string>

#include <yaml-cpp/yaml.h>

#include "quietstep/experiments/simulation_run.h"

namespace quietstep::experiments {

// Throws ConfigError naming the file and the key on any problem.
sim::RunOptions loadScenario(const std::string& path);
// `origin` names the source in error messages.
sim::RunOptions scenarioFromYaml(const YAML::Node& node, const std::string& origin);

}  // namespace quietstep::experiments
