// Summary statistics shared by every command that measures: quantiles and ROC AUC.
#pragma once

#include <vector>

namespace mechsearch {

// linearly interpolated quantile, p in [0, 1] (p = 0.5 is the median); 0 for no values
double Quantile(std::vector<double> values, double p);
inline double Median(std::vector<double> values) { return Quantile(std::move(values), 0.5); }

// ROC AUC of scores for positives against negatives (Mann-Whitney U with mid-ranks for
// ties); -1 when either class is empty
double RocAuc(const std::vector<double>& scores, const std::vector<char>& positive);

}  // namespace mechsearch
