#pragma once
// One closed-loop run in MuJoCo, lock-step and deterministic: the robot lies down,
// stands up, settles, then walks (or stands) with the commanded velocity for the
// given duration. Writes an optional CSV time series and summary.json.
#include <functional>

#include "quietstep/experiments/run_summary.h"
#include "quietstep/sim/run_options.h"
#include "quietstep/sim/tick_sample.h"

namespace quietstep::experiments {

// Called every control tick (for tests that need more than the summary).
using TickObserver = std::function<void(const sim::TickSample&)>;

// Throws std::runtime_error (or ConfigError) with one clear line on bad options or files.
RunSummary runSimulation(const sim::RunOptions& options, const TickObserver& observer = {});

}  // namespace quietstep::experiments
