#include "quietstep/gait/gait_schedule.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace quietstep::gait {

namespace {

// Largest double below 1: the upper end of every half-open [0, 1) quantity.
constexpr double kBelowOne = 1.0 - std::numeric_limits<double>::epsilon() / 2.0;

[[noreturn]] void throwInvalid(const std::string& what, double value, const std::string& rule) {
  std::ostringstream msg;
  msg.precision(17);
  msg << "GaitSchedule: " << what << " = " << value << " is invalid (" << rule << ")";
  throw std::invalid_argument(msg.str());
}

void requirePositiveFinite(const std::string& what, double value) {
  if (!std::isfinite(value) || value <= 0.0) throwInvalid(what, value, "must be finite and > 0");
}

void requireFiniteTime(double t) {
  if (!std::isfinite(t)) throwInvalid("t", t, "must be finite");
}

void validate(const GaitParams& p) {
  requirePositiveFinite("period", p.period);
  // The negated comparison also rejects NaN.
  if (!(p.duty_factor > 0.0 && p.duty_factor <= 1.0)) {
    throwInvalid("duty_factor", p.duty_factor, "must be in (0, 1]");
  }
  for (Leg leg : kAllLegs) {
    const double offset = p.phase_offsets[legIndex(leg)];
    if (!(offset >= 0.0 && offset < 1.0)) {
      throwInvalid("phase_offsets[" + std::string(legName(leg)) + "]", offset, "must be in [0, 1)");
    }
  }
}

Vec4 offsets(double fr, double fl, double rr, double rl) {
  Vec4 v;
  v[legIndex(Leg::FR)] = fr;
  v[legIndex(Leg::FL)] = fl;
  v[legIndex(Leg::RR)] = rr;
  v[legIndex(Leg::RL)] = rl;
  return v;
}

}  // namespace

GaitSchedule::GaitSchedule(GaitParams params) : params_(std::move(params)) { validate(params_); }

GaitSchedule GaitSchedule::trot(double swing_time, double stance_time) {
  requirePositiveFinite("trot swing_time", swing_time);
  requirePositiveFinite("trot stance_time", stance_time);
  GaitParams p;
  p.name = "trot";
  p.period = swing_time + stance_time;
  p.duty_factor = stance_time / p.period;
  // Diagonal pairs FR+RL and FL+RR, half a period apart.
  p.phase_offsets = offsets(0.0, 0.5, 0.5, 0.0);
  return GaitSchedule(std::move(p));
}

GaitSchedule GaitSchedule::walk(double swing_time) {
  requirePositiveFinite("walk swing_time", swing_time);
  GaitParams p;
  p.name = "walk";
  p.period = 4.0 * swing_time;
  p.duty_factor = 0.75;
  // A leg swings while t / period lies in [0.75 - offset, 1 - offset) mod 1, so these offsets give
  // the lateral sequence RL [0, 1/4), FL [1/4, 1/2), RR [1/2, 3/4), FR [3/4, 1): each hind leg is
  // followed by the fore leg of the same side, and exactly one leg is in the air at a time.
  p.phase_offsets = offsets(0.0, 0.5, 0.25, 0.75);
  return GaitSchedule(std::move(p));
}

GaitSchedule GaitSchedule::stand() {
  GaitParams p;
  p.name = "stand";
  p.period = 1.0;
  p.duty_factor = 1.0;
  p.phase_offsets = Vec4::Zero();
  return GaitSchedule(std::move(p));
}

// Any finite t is accepted; negative times continue the schedule periodically backwards.
double GaitSchedule::cyclePhase(Leg leg, double t) const {
  requireFiniteTime(t);
  // fmod is exact, so large t (hours of running) loses no phase resolution the way t / period
  // followed by floor would; the remainder is then normalised with floor against rounding.
  double r = std::fmod(t, params_.period) / params_.period + params_.phase_offsets[legIndex(leg)];
  r -= std::floor(r);
  // r < 0 or r == 1 can only come from rounding of a value just below an integer.
  return (r >= 0.0 && r < 1.0) ? r : 0.0;
}

bool GaitSchedule::inStance(Leg leg, double t) const { return cyclePhase(leg, t) < params_.duty_factor; }

double GaitSchedule::stanceProgress(Leg leg, double t) const {
  const double phi = cyclePhase(leg, t);
  if (phi >= params_.duty_factor) return 0.0;
  return std::min(phi / params_.duty_factor, kBelowOne);
}

double GaitSchedule::swingProgress(Leg leg, double t) const {
  const double phi = cyclePhase(leg, t);
  if (phi < params_.duty_factor) return 0.0;
  return std::min((phi - params_.duty_factor) / (1.0 - params_.duty_factor), kBelowOne);
}

double GaitSchedule::timeToTouchdown(Leg leg, double t) const {
  const double phi = cyclePhase(leg, t);
  if (phi < params_.duty_factor) return 0.0;
  return (1.0 - phi) * params_.period;
}

double GaitSchedule::timeToLiftoff(Leg leg, double t) const {
  if (isStanding()) return std::numeric_limits<double>::infinity();
  const double phi = cyclePhase(leg, t);
  if (phi < params_.duty_factor) return (params_.duty_factor - phi) * params_.period;
  // In swing: the rest of this swing, then a whole stance.
  return (1.0 - phi + params_.duty_factor) * params_.period;
}

ContactFlags GaitSchedule::contacts(double t) const {
  ContactFlags flags{};
  for (Leg leg : kAllLegs) flags[legIndex(leg)] = inStance(leg, t);
  return flags;
}

ContactTable GaitSchedule::contactTable(double t, int horizon, double dt) const {
  if (horizon < 0) throwInvalid("horizon", horizon, "must be >= 0");
  requirePositiveFinite("dt", dt);
  ContactTable table;
  table.reserve(static_cast<std::size_t>(horizon));
  for (int k = 0; k < horizon; ++k) table.push_back(contacts(t + (k + 0.5) * dt));
  return table;
}

void describe(SettingsVisitor& v, GaitSettings& s) {
  v.field("type", s.type, {"trot", "walk", "stand"}, "the foot sequence");
  v.field("swing_time", s.swing_time, {0.05, 1.0}, "s a foot is in the air");
  v.field("stance_time", s.stance_time, {0.05, 2.0}, "s a foot is down (trot)");
}

GaitSchedule makeGait(const GaitSettings& s) {
  if (s.type == "walk") return GaitSchedule::walk(s.swing_time);
  if (s.type == "stand") return GaitSchedule::stand();
  return GaitSchedule::trot(s.swing_time, s.stance_time);
}

}  // namespace quietstep::gait
