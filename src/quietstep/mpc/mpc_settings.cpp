#include "quietstep/mpc/mpc_settings.h"

namespace quietstep::mpc {

void describe(SettingsVisitor& v, MpcSettings& s) {
  v.field("horizon", s.horizon, {1, 100}, "steps");
  v.field("dt", s.dt, {0.002, 0.1}, "s per step; the fixed-rate MPC runs once per step");
  v.field("max_normal_force", s.max_normal_force, {10.0, 1000.0}, "N per stance foot");
  v.field("latency", s.latency, {0.0, 0.1}, "s before a lock-step solution may be used");
  v.field("latency_model", s.latency_model, {"fixed", "measured"},
          "lock-step latency: the fixed one, or the measured compute time (not deterministic)");
}

}  // namespace quietstep::mpc
