#pragma once
// The closed-loop tests' runs, built in one place: the convex-MPC baseline and the quiet profile
// on flat ground, the stair profile with the simulated D435, and the guide-dog stairs course. None
// writes files (output_dir "").
#include <string>

#include "quietstep/model/robot_model.h"
#include "quietstep/sim/run_options.h"
#include "support/test_paths.h"

namespace quietstep::test {

// The convex-MPC baseline (the embedded defaults: trot, 0.25 s swing) on ground truth's model.
inline sim::RunOptions baselineWalk(double speed, double yaw_rate, double duration) {
  sim::RunOptions o;
  o.controller.name = "cmpc";
  o.speed = speed;
  o.yaw_rate = yaw_rate;
  o.duration = duration;
  o.output_dir = "";
  return o;
}

// A profile's walk: `controller` with `profile` at `speed` for `duration` s.
inline sim::RunOptions profileWalk(const std::string& controller, const std::string& profile, double speed,
                                   double duration) {
  sim::RunOptions o;
  o.controller.name = controller;
  o.controller.profile = profile;
  o.speed = speed;
  o.duration = duration;
  o.output_dir = "";
  return o;
}

// The `make run` demo: the quiet profile (NMPC, config/quiet.yaml) at 1.0 m/s.
inline sim::RunOptions quietWalk(double duration = 20.0) {
  return profileWalk("nmpc", "config/quiet.yaml", 1.0, duration);
}

// The stair profile (config/stairs.yaml) with the simulated D435 feeding its map.
inline sim::RunOptions stairProfile() {
  sim::RunOptions o = profileWalk("nmpc", "config/stairs.yaml", 0.6, 20.0);
  o.camera = true;
  return o;
}

// The guide-dog course of E5 (flat, three 13/60 steps, landing, ramp down), 1.5 m ahead, with the
// handler's "go" at both pauses (8 s and 28 s into the walk). Seed 0: the course as drawn; a seed > 0
// jitters the stair dimensions and the start pose, and draws the sensor noise and depth noise from it.
inline sim::RunOptions stairCourse(unsigned seed) {
  sim::RunOptions o = stairProfile();
  o.terrain.type = "course";
  o.terrain.start = 1.5;
  if (seed > 0) {
    o.terrain.jitter = true;
    o.terrain.seed = o.seed = o.camera_config.seed = seed;
  }
  o.duration = 45.0;
  o.operator_events = {{8.0, behavior::OperatorAction::kGo}, {28.0, behavior::OperatorAction::kGo}};
  return o;
}

// The radius of the Go1's foot spheres, from the model (a foot on the ground has its centre this high).
inline double footRadius() {
  static const double radius = model::RobotModel(go1Model()).legGeometry(Leg::FR).foot_radius;
  return radius;
}

}  // namespace quietstep::test
