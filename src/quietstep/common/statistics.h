#pragma once
// Small statistics shared by the run summaries (simulation and robot).
#include <vector>

namespace quietstep {

// Nearest-rank percentile, p in (0, 1]; 0 for no values.
double percentile(std::vector<double> values, double p);

}  // namespace quietstep
