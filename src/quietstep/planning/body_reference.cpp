#include "quietstep/planning/body_reference.h"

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
  msg << "bodyReference: " << what << " = " << value << " is invalid (" << rule << ")";
  throw std::invalid_argument(msg.str());
}

constexpr double kMaxPositionLead = 0.10;     // m, the reference's x, y kept this close to the measured
constexpr double kMaxYawLead = 0.25;          // rad, its yaw kept this close to the measured
constexpr double kGroundTimeConstant = 0.25;  // s, low-pass of the height and pitch over terrain
constexpr double kMaxTerrainPitch = 0.35;     // rad
constexpr double kTerrainPitchShare = 0.6;    // of the slope under the feet: keeps the rear hips higher

double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// Below this |theta| the series are used; their first dropped terms are theta^6 / 5040 and
// theta^7 / 40320, far under double resolution here, so both branches agree to rounding.
constexpr double kSeriesThreshold = 1e-3;

// For a yaw change theta over time t, the displacement of a body moving with constant body-frame
// velocity v_body is Rz(yaw0) * t * [[a, -b], [b, a]] * v_body with
//   a = sin(theta) / theta,  b = (1 - cos(theta)) / theta = 2 sin^2(theta / 2) / theta,
// i.e. (1/t) * integral of Rz(omega tau) over [0, t]. The half-angle form of b avoids the
// cancellation in 1 - cos(theta); the series handle theta -> 0 (a -> 1, b -> 0).
struct ArcFactors {
  double a, b;
};

ArcFactors arcFactors(double theta) {
  if (std::abs(theta) < kSeriesThreshold) {
    const double th2 = theta * theta;
    return {1.0 - th2 / 6.0 * (1.0 - th2 / 20.0), 0.5 * theta * (1.0 - th2 / 12.0 * (1.0 - th2 / 30.0))};
  }
  const double half_sin = std::sin(0.5 * theta);
  return {std::sin(theta) / theta, 2.0 * half_sin * half_sin / theta};
}

}  // namespace

// start.velocity_world and start.yaw_rate are not used: the command alone defines the motion.
BodyReferencePoint integrateBodyReference(const BodyReferencePoint& start, const VelocityCommand& cmd,
                                          double t) {
  if (!std::isfinite(t)) throwInvalid("t", t, "must be finite");
  const double theta = cmd.yaw_rate * t;
  const ArcFactors f = arcFactors(theta);
  const Vec3 chord_yaw0(t * (f.a * cmd.vx - f.b * cmd.vy), t * (f.b * cmd.vx + f.a * cmd.vy), 0.0);

  BodyReferencePoint out;
  out.position_world = start.position_world + so3::rotationZ(start.yaw) * chord_yaw0;
  out.yaw = start.yaw + theta;  // not wrapped, so the MPC reference stays continuous
  out.velocity_world = so3::rotationZ(out.yaw) * Vec3(cmd.vx, cmd.vy, 0.0);
  out.yaw_rate = cmd.yaw_rate;
  return out;
}

std::vector<BodyReferencePoint> bodyReferenceTrajectory(const BodyReferencePoint& start,
                                                        const VelocityCommand& cmd, double dt, int steps) {
  if (!(std::isfinite(dt) && dt > 0.0)) throwInvalid("dt", dt, "must be finite and > 0");
  if (steps < 0) throwInvalid("steps", steps, "must be >= 0");
  std::vector<BodyReferencePoint> points;
  points.reserve(static_cast<std::size_t>(steps));
  // Each point straight from the start (not chained), so no error accumulates along the horizon.
  for (int k = 1; k <= steps; ++k) points.push_back(integrateBodyReference(start, cmd, k * dt));
  return points;
}

BodyReferenceTracker::BodyReferenceTracker(double body_height, double dt) : body_height_(body_height), dt_(dt) {
  if (!(std::isfinite(dt) && dt > 0.0)) throwInvalid("dt", dt, "must be finite and > 0");
}

void BodyReferenceTracker::reset(const Vec3& position_world, double yaw, double ground_height) {
  reference_.position_world = position_world;
  reference_.yaw = yaw;
  reference_.ground_height = ground_height;
}

// One Euler step of the command per control period, then the leads; the horizon reference starts
// from here (bodyReferenceTrajectory, the exact arc). The step stays Euler so that the refactoring
// that introduced this class changed no result: the exact arc over one period (integrateBodyReference)
// differs from it by ~v dt^2 yaw_rate / 2 and changes the E5 stair runs measurably (the
// "no-behaviour-change" check of docs/architecture.md). Switching is a one-line change here.
const BodyReference& BodyReferenceTracker::update(const VelocityCommand& c, const Vec3& measured_position,
                                                  double measured_yaw, const std::optional<GroundUnderFeet>& ground) {
  BodyReference& r = reference_;
  r.command = c;
  r.position_world += so3::rotationZ(r.yaw) * Vec3(c.vx, c.vy, 0.0) * dt_;
  r.yaw = wrapAngle(r.yaw + c.yaw_rate * dt_);
  for (int i = 0; i < 2; ++i)
    r.position_world[i] = std::clamp(r.position_world[i], measured_position[i] - kMaxPositionLead,
                                     measured_position[i] + kMaxPositionLead);
  if (ground) followGround(*ground);
  r.position_world.z() = r.ground_height + body_height_;
  r.yaw = wrapAngle(measured_yaw + std::clamp(wrapAngle(r.yaw - measured_yaw), -kMaxYawLead, kMaxYawLead));
  r.velocity_world = so3::rotationZ(r.yaw) * Vec3(c.vx, c.vy, 0.0);
  return r;
}

// The mean of the ground heights, and the slope from the rear pair to the front pair (nose up on
// the way up).
void BodyReferenceTracker::followGround(const GroundUnderFeet& g) {
  const double pitch =
      std::clamp(kTerrainPitchShare * std::atan2(g.rear - g.front, g.hip_spacing), -kMaxTerrainPitch, kMaxTerrainPitch);
  const double alpha = dt_ / (kGroundTimeConstant + dt_);
  reference_.ground_height += alpha * (0.5 * (g.front + g.rear) - reference_.ground_height);
  reference_.pitch += alpha * (pitch - reference_.pitch);
}

}  // namespace quietstep::planning
