#pragma once
// What every MPC strategy shares in a profile (mpc:): the horizon, the normal-force limit of a
// stance foot and the lock-step latency model. The strategies' own weights are cmpc: and nmpc:.
#include <string>

#include "quietstep/common/settings.h"

namespace quietstep::mpc {

struct MpcSettings {
  int horizon = 20;                     // steps
  double dt = 0.025;                    // s per step (the fixed-rate MPC runs once per step)
  double max_normal_force = 150.0;      // N per stance foot
  double latency = 0.0;                 // s before a lock-step solution may be used
  std::string latency_model = "fixed";  // fixed | measured (the compute time; not deterministic)
};
void describe(SettingsVisitor& v, MpcSettings& s);

}  // namespace quietstep::mpc
