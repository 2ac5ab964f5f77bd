// Shared statistics: quantiles interpolate, ROC AUC ranks with ties.
#include <gtest/gtest.h>

#include "mechsearch/base/statistics.h"

namespace mechsearch {
namespace {

TEST(Statistics, QuantilesInterpolateBetweenSortedValues) {
  EXPECT_EQ(Quantile({}, 0.5), 0.0);
  EXPECT_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({0, 10}, 0.95), 9.5);
  EXPECT_EQ(Quantile({5, 7}, 2.0), 7.0);  // p is clamped to [0, 1]
}

TEST(Statistics, RocAucRanksPositivesAboveNegatives) {
  EXPECT_DOUBLE_EQ(RocAuc({0.9, 0.8, 0.1, 0.2}, {1, 1, 0, 0}), 1.0);
  EXPECT_DOUBLE_EQ(RocAuc({0.1, 0.2, 0.9, 0.8}, {1, 1, 0, 0}), 0.0);
  EXPECT_DOUBLE_EQ(RocAuc({0.5, 0.5, 0.5}, {1, 0, 1}), 0.5);  // ties count one half
  EXPECT_EQ(RocAuc({0.3, 0.4}, {1, 1}), -1);                  // no negatives
}

}  // namespace
}  // namespace mechsearch
