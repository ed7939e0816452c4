// The nearest-rank percentile of common/statistics.h, against ranks counted by hand.
#include <gtest/gtest.h>

#include <vector>

#include "quietstep/common/statistics.h"

namespace quietstep {
namespace {

TEST(Percentile, NearestRankOfUnsortedValues) {
  std::vector<double> values;
  for (int i = 100; i >= 1; --i) values.push_back(i);
  EXPECT_DOUBLE_EQ(percentile(values, 0.95), 95.0);
  EXPECT_DOUBLE_EQ(percentile(values, 0.5), 50.0);
  EXPECT_DOUBLE_EQ(percentile(values, 1.0), 100.0);
  EXPECT_DOUBLE_EQ(percentile({3.0, 1.0, 2.0}, 0.5), 2.0);  // rank ceil(1.5) = 2
  EXPECT_DOUBLE_EQ(percentile({7.0}, 0.01), 7.0);
  EXPECT_DOUBLE_EQ(percentile({}, 0.95), 0.0);
}

}  // namespace
}  // namespace quietstep
