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
}

Vec3 horizontal(const Vec3& v) { return Vec3(v.x(), v.y(), 0.0); }

}  // namespace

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

  // Keep the foot inside a kinematic box around the hip.
  Vec3 offset = raibert + capture + centrifugal;
  offset.x() = std::clamp(offset.x(), -params_.max_offset, params_.max_offset);
  offset.y() = std::clamp(offset.y(), -params_.max_offset, params_.max_offset);

  Vec3 foothold_world = hip_td_world + offset;
  foothold_world.z() = in.ground_height;
  return foothold_world;
}

void describe(SettingsVisitor& v, FootholdSettings& s) {
  v.field("capture_gain_scale", s.capture_gain_scale, {0.0, 3.0}, "times sqrt(h/g), the capture-point gain");
  v.field("max_offset", s.max_offset, {0.01, 0.5}, "m, clamp of the Raibert + capture-point offset");
  v.field("lateral_offset", s.lateral_offset, {-0.05, 0.1}, "m, extra outward offset of the nominal foothold");
}

}  // namespace quietstep::planning
