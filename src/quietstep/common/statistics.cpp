#include "quietstep/common/statistics.h"

#include <algorithm>
#include <cmath>

namespace quietstep {

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<size_t>(std::ceil(p * static_cast<double>(values.size()) - 1e-9));
  return values[std::clamp<size_t>(rank, 1, values.size()) - 1];
}

}  // namespace quietstep
