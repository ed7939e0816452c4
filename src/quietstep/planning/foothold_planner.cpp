#include "quietstep/planning/foothold_planner.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "quietstep/common/so3.h"

namespace quietstep::planning {

namespace {

[[noreturn]] void throwInvalid(const std::string& what, double value, const std::string& rule) {
  std::ostringstream msg;
  msg.precision(17);
  msg << "FootholdPlanner: " << what << " = " << value << " is invalid (" << rule << ")";
  throw std::invalid_argument(msg.str());
}

// The negated comparisons below also reject NaN.
void requirePositive(const std::string& what, double value) {
  if (!(std::isfinite(value) && value > 0.0)) throwInvalid(what, value, "must be finite and > 0");
}

void requireNonNegative(const std::string& what, double value) {
  if (!(std::isfinite(value) && value >= 0.0)) throwInvalid(what, value, "must be finite and >= 0");
}

void validate(const std::array<Vec3, kNumLegs>& nominal_foot_body, const FootholdSettings& p) {
  requirePositive("gravity", p.gravity);
  requireNonNegative("capture_gain_scale", p.capture_gain_scale);
  requirePositive("max_offset", p.max_offset);
  if (!std::isfinite(p.lateral_offset)) throwInvalid("lateral_offset", p.lateral_offset, "must be finite");
  requireNonNegative("external_force_gain", p.external_force_gain);
  requirePositive("max_external_offset", p.max_external_offset);
  requireNonNegative("external_force_dead_band", p.external_force_dead_band);
  for (Leg leg : kAllLegs) {
    const Vec3& foot = nominal_foot_body[legIndex(leg)];
    for (int axis = 0; axis < 2; ++axis) {
      if (!std::isfinite(foot[axis])) {
        throwInvalid("nominal_foot_body[" + std::string(legName(leg)) + "]." + (axis == 0 ? "x" : "y"),
                     foot[axis], "must be finite");
      }
    }
  }
}

void validate(const FootholdInput& in, double time_to_touchdown) {
  requireNonNegative("time_to_touchdown", time_to_touchdown);
  requirePositive("com_height", in.com_height);
  requireNonNegative("stance_time", in.stance_time);
  requireNonNegative("weight", in.weight);
  for (int axis = 0; axis < 3; ++axis)
    if (!std::isfinite(in.external_force_world[axis]))
      throwInvalid("external_force_world[" + std::to_string(axis) + "]", in.external_force_world[axis],
                   "must be finite");
}

Vec3 horizontal(const Vec3& v) { return Vec3(v.x(), v.y(), 0.0); }

// The force with its horizontal part's magnitude shortened by dead_band (zero inside it).
Vec3 withDeadBand(const Vec3& force, double dead_band) {
  const double magnitude = horizontal(force).norm();
  const double scale = magnitude > dead_band ? (magnitude - dead_band) / magnitude : 0.0;
  return Vec3(scale * force.x(), scale * force.y(), force.z());
}

}  // namespace

Vec3 externalForceOffset(const Vec3& external_force_world, double weight, double com_height, double max_offset) {
  requireNonNegative("weight", weight);
  requirePositive("com_height", com_height);
  requirePositive("max_offset", max_offset);
  if (!external_force_world.allFinite())
    throwInvalid("external force norm", external_force_world.norm(), "must be finite");
  if (weight == 0.0) return Vec3::Zero();
  // The feet carry the weight less what the force lifts, never less than half of it.
  const double support = std::max(weight - external_force_world.z(), 0.5 * weight);
  Vec3 offset = (com_height / support) * horizontal(external_force_world);
  offset.x() = std::clamp(offset.x(), -max_offset, max_offset);
  offset.y() = std::clamp(offset.y(), -max_offset, max_offset);
  return offset;
}

FootholdPlanner::FootholdPlanner(const std::array<Vec3, kNumLegs>& nominal_foot_body, FootholdSettings params)
    : nominal_(nominal_foot_body), params_(params) {
  validate(nominal_, params_);
  for (Leg leg : kAllLegs) nominal_[legIndex(leg)].y() += leftSign(leg) * params_.lateral_offset;
}

Vec3 FootholdPlanner::plan(Leg leg, const FootholdInput& in, double time_to_touchdown) const {
  validate(in, time_to_touchdown);
  const double h = in.com_height;
  const double g = params_.gravity;
  const Vec3 v_cmd_world = so3::rotationZ(in.yaw) * horizontal(in.velocity_cmd_body);
  const Vec3 v_world = horizontal(in.velocity_world);
  const Vec3 omega_cmd_world(0.0, 0.0, in.yaw_rate_cmd);

  // Where the hip will be at touchdown if the body follows the command from now on.
  const double yaw_td = in.yaw + in.yaw_rate_cmd * time_to_touchdown;
  const Vec3 hip_td_world = horizontal(in.position_world) + v_cmd_world * time_to_touchdown +
                            so3::rotationZ(yaw_td) * horizontal(nominal_[legIndex(leg)]);

  // Raibert: centre the stance on the hip. Capture: step into a velocity error (LIP time
  // constant sqrt(h/g)). Centrifugal: lean out of a commanded turn.
  const Vec3 raibert = v_cmd_world * (0.5 * in.stance_time);
  const Vec3 capture = params_.capture_gain_scale * std::sqrt(h / g) * (v_world - v_cmd_world);
  const Vec3 centrifugal = (h / (2.0 * g)) * v_world.cross(omega_cmd_world);

  // External: move the support diagonal to where the feet hold a steady external force without
  // rolling the trunk (see the header).
  const Vec3 external =
      params_.external_force_gain *
      externalForceOffset(withDeadBand(in.external_force_world, params_.external_force_dead_band), in.weight, h,
                          params_.max_external_offset);

  // Keep the foot inside a kinematic box around the hip.
  Vec3 offset = raibert + capture + centrifugal + external;
  offset.x() = std::clamp(offset.x(), -params_.max_offset, params_.max_offset);
  offset.y() = std::clamp(offset.y(), -params_.max_offset, params_.max_offset);

  Vec3 foothold_world = hip_td_world + offset;
  foothold_world.z() = in.ground_height;
  return foothold_world;
}

void describe(SettingsVisitor& v, FootholdSettings& s) {
  v.field("capture_gain_scale", s.capture_gain_scale, {0.0, 3.0}, "times sqrt(h/g), the capture-point gain");
  v.field("max_offset", s.max_offset, {0.01, 0.5},
          "m, clamp of the whole offset from the hip (Raibert, capture point, turn, external force)");
  v.field("lateral_offset", s.lateral_offset, {-0.05, 0.1}, "m, extra outward offset of the nominal foothold");
  v.field("external_force_gain", s.external_force_gain, {0.0, 1.5},
          "share of the offset that holds the estimated external force without a moment (0: off; needs "
          "disturbance_observer.enabled)");
  v.field("max_external_offset", s.max_external_offset, {0.001, 0.2}, "m, clamp of that offset");
  v.field("external_force_dead_band", s.external_force_dead_band, {0.0, 50.0},
          "N, taken off the horizontal force's magnitude before the offset (the estimate's bias)");
}

}  // namespace quietstep::planning
