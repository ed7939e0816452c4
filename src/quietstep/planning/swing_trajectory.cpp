#include "quietstep/planning/swing_trajectory.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace quietstep::planning {

namespace {

[[noreturn]] void throwInvalid(const std::string& what, const std::string& value, const std::string& rule) {
  throw std::invalid_argument("SwingTrajectory: " + what + " = " + value + " is invalid (" + rule + ")");
}

std::string str(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

std::string str(const Vec3& v) { return "(" + str(v.x()) + ", " + str(v.y()) + ", " + str(v.z()) + ")"; }

void requireFinite(const std::string& what, const Vec3& p) {
  if (!p.allFinite()) throwInvalid(what, str(p), "must be finite");
}

void validate(double duration, const SwingSettings& params) {
  if (!std::isfinite(duration) || duration <= 0.0) {
    throwInvalid("duration", str(duration), "must be finite and > 0");
  }
  if (!std::isfinite(params.apex_height) || params.apex_height <= 0.0) {
    throwInvalid("apex_height", str(params.apex_height), "must be finite and > 0");
  }
  // The negated comparison also rejects NaN.
  if (!(params.lift_fraction > 0.0 && params.lift_fraction < 1.0)) {
    throwInvalid("lift_fraction", str(params.lift_fraction), "must be in (0, 1)");
  }
  if (!(params.step_up_delay >= 0.0 && params.step_up_delay < params.lift_fraction)) {
    throwInvalid("step_up_delay", str(params.step_up_delay), "must be in [0, lift_fraction)");
  }
  if (!(params.landing_speed >= 0.0 && std::isfinite(params.landing_speed))) {
    throwInvalid("landing_speed", str(params.landing_speed), "must be finite and >= 0");
  }
  if (!(params.landing_height > 0.0 && std::isfinite(params.landing_height))) {
    throwInvalid("landing_height", str(params.landing_height), "must be finite and > 0");
  }
  if (!(params.landing_depth >= 0.0 && std::isfinite(params.landing_depth))) {
    throwInvalid("landing_depth", str(params.landing_depth), "must be finite and >= 0");
  }
}

// A path that climbs (a step up ahead) holds x, y for the first step_up_delay of the swing.
constexpr double kClimbThreshold = 0.02;  // m

// Quintic smoothstep and its derivatives in the normalised time u in [0, 1]; value, first and
// second derivative are 0/0/0 at u = 0 and 1/0/0 at u = 1.
struct Smoothstep {
  double s, ds, dds;
};

Smoothstep smoothstep(double u) {
  const double u2 = u * u;
  const double u3 = u2 * u;
  return {u3 * (10.0 - 15.0 * u + 6.0 * u2),  //
          30.0 * u2 * (1.0 - 2.0 * u + u2),   //
          60.0 * u * (1.0 - 3.0 * u + 2.0 * u2)};
}

enum class Order { Position, Velocity, Acceleration };

// The quintic Hermite basis of an end velocity: g(u) = -4 u^3 + 7 u^4 - 3 u^5 has value, slope and
// curvature 0 at u = 0, and value 0, slope 1, curvature 0 at u = 1 (negative in between: a segment
// that arrives moving does not overshoot its end point).
Smoothstep endVelocityBasis(double u) {
  const double u2 = u * u;
  const double u3 = u2 * u;
  return {u3 * (-4.0 + 7.0 * u - 3.0 * u2),  //
          u2 * (-12.0 + 28.0 * u - 15.0 * u2),  //
          u * (-24.0 + 84.0 * u - 60.0 * u2)};
}

// amplitude x a basis function of the normalised time u = t / span (clamped to [0, 1]), or its time
// derivatives: the chain rule gives the 1/span and 1/span^2 factors.
double inTime(Smoothstep (*basis)(double), double amplitude, double t, double span, Order order) {
  const Smoothstep b = basis(std::clamp(t / span, 0.0, 1.0));
  if (order == Order::Position) return amplitude * b.s;
  return order == Order::Velocity ? amplitude * b.ds / span : amplitude * b.dds / (span * span);
}

// One smoothstep segment from a to b over a time span, evaluated at time t since the segment
// start (t within [0, span]).
double segment(double a, double b, double t, double span, Order order) {
  // (1 - s) a + s b rather than a + s (b - a), so both end points are reproduced exactly.
  if (order == Order::Position) {
    const double s = inTime(smoothstep, 1.0, t, span, order);
    return (1.0 - s) * a + s * b;
  }
  return inTime(smoothstep, b - a, t, span, order);
}

// A segment from a (at rest) to b, arriving with velocity v_end (acceleration zero at both ends).
double segmentArriving(double a, double b, double v_end, double t, double span, Order order) {
  return segment(a, b, t, span, order) + inTime(endVelocityBasis, v_end * span, t, span, order);
}

// Where a landing starts within a descent of `span` s: its time and its height above the touchdown.
struct LandingTiming {
  double start_time, start_height;
};

LandingTiming landingTiming(double span, const SwingSettings& params) {
  const double landing_span = params.landing_height + params.landing_depth;
  const double landing_time = std::min(landing_span / params.landing_speed, 0.5 * span);
  // The share of the landing that fits (1 unless capped), taken from its height and depth alike.
  const double share = params.landing_speed * landing_time / landing_span;
  const double start_time = span - landing_time;
  return {start_time, share * params.landing_height};
}

// The descent from the apex: at rest to the touchdown, or with a landing, a quintic to landing_height
// above it that arrives at landing_speed and then that speed to landing_depth below it.
double descent(double apex_z, double touchdown_z, double t, double span, const SwingSettings& params, Order order) {
  if (params.landing_speed <= 0.0) return segment(apex_z, touchdown_z, t, span, order);
  const LandingTiming landing = landingTiming(span, params);
  const double landing_start_z = touchdown_z + landing.start_height;
  if (t < landing.start_time)
    return segmentArriving(apex_z, landing_start_z, -params.landing_speed, t, landing.start_time, order);
  if (order == Order::Position) return landing_start_z - params.landing_speed * (t - landing.start_time);
  return order == Order::Velocity ? -params.landing_speed : 0.0;
}

// The whole swing at time t (already clamped to [0, duration]).
struct Apex {
  double clearance_z, ceiling_z, min_clearance;
};

Vec3 evaluate(const Vec3& p0, const Vec3& p1, const Apex& apex, double duration, const SwingSettings& params, double t,
              Order order) {
  const double clearance_z = apex.clearance_z;
  const double top = std::max({p0.z(), p1.z(), clearance_z});
  const double t_hold = top > p0.z() + kClimbThreshold ? params.step_up_delay * duration : 0.0;
  Vec3 out;
  out.x() = segment(p0.x(), p1.x(), t - t_hold, duration - t_hold, order);
  out.y() = segment(p0.y(), p1.y(), t - t_hold, duration - t_hold, order);
  const double apex_z = std::max(std::min(top + params.apex_height, apex.ceiling_z), top + apex.min_clearance);
  const double t_apex = params.lift_fraction * duration;
  out.z() = t < t_apex ? segment(p0.z(), apex_z, t, t_apex, order)
                       : descent(apex_z, p1.z(), t - t_apex, duration - t_apex, params, order);
  return out;
}

double clampTime(double t, double duration) {
  if (std::isnan(t)) throwInvalid("t", str(t), "must not be NaN");
  return std::clamp(t, 0.0, duration);
}

}  // namespace

SwingTrajectory::SwingTrajectory(const Vec3& liftoff_world, const Vec3& touchdown_world, double duration,
                                 SwingSettings params)
    : liftoff_(liftoff_world), touchdown_(touchdown_world), duration_(duration), params_(params) {
  validate(duration_, params_);
  requireFinite("liftoff_world", liftoff_);
  requireFinite("touchdown_world", touchdown_);
}

// Only the end point moves, so a mid-swing re-plan shifts the remaining path (and the current
// point by (new - old) * s(tau)); the caller decides how often to re-plan.
void SwingTrajectory::setTouchdown(const Vec3& touchdown_world) {
  requireFinite("touchdown_world", touchdown_world);
  touchdown_ = touchdown_world;
}

void SwingTrajectory::setCeiling(double ceiling_z, double min_clearance) {
  if (std::isnan(ceiling_z) || !(min_clearance >= 0.0))
    throwInvalid("ceiling_z / min_clearance", str(ceiling_z) + " / " + str(min_clearance), "not NaN / >= 0");
  ceiling_z_ = ceiling_z;
  min_clearance_ = min_clearance;
}

void SwingTrajectory::setClearance(double clearance_z) {
  if (std::isnan(clearance_z)) throwInvalid("clearance_z", str(clearance_z), "must not be NaN");
  clearance_z_ = clearance_z;
}

// Clamping t is enough for the derivatives to vanish outside [0, duration]: the smoothstep's
// first and second derivatives are zero at both ends. With a landing the vertical velocity stays
// -landing_speed at and after the end (a late foot carries on down: FootstepPlanner's late descent).
Vec3 SwingTrajectory::position(double t) const {
  return evaluate(liftoff_, touchdown_, Apex{clearance_z_, ceiling_z_, min_clearance_}, duration_, params_, clampTime(t, duration_), Order::Position);
}

Vec3 SwingTrajectory::velocity(double t) const {
  return evaluate(liftoff_, touchdown_, Apex{clearance_z_, ceiling_z_, min_clearance_}, duration_, params_, clampTime(t, duration_), Order::Velocity);
}

Vec3 SwingTrajectory::acceleration(double t) const {
  return evaluate(liftoff_, touchdown_, Apex{clearance_z_, ceiling_z_, min_clearance_}, duration_, params_, clampTime(t, duration_), Order::Acceleration);
}

void describe(SettingsVisitor& v, SwingSettings& s) {
  v.field("apex_height", s.apex_height, {0.01, 0.25},
          "m above the higher of lift-off, touchdown and the terrain between");
  v.field("lift_fraction", s.lift_fraction, {0.1, 0.9}, "share of the swing rising (the paper: 35 % up, 65 % down)");
  v.field("step_up_delay", s.step_up_delay, {0.0, 0.5}, "share of the swing x, y wait on a step up (< lift_fraction)");
  v.field("landing_speed", s.landing_speed, {0.0, 1.0},
          "m/s down over the last landing_height of the descent; 0: the descent ends at rest");
  v.field("landing_height", s.landing_height, {0.001, 0.05},
          "m above the touchdown the landing at landing_speed starts (at most half the descent's time)");
  v.field("landing_depth", s.landing_depth, {0.0, 0.03},
          "m below the touchdown the landing reaches at the scheduled touchdown (a lagging foot still lands on time)");
}

}  // namespace quietstep::planning
