// Summary statistics shared by every command that measures: quantiles, ROC AUC, intervals for
// rates and means, paired and independent differences with their tests, and verdicts that say
// "cannot tell" when an interval straddles the threshold of a claim. Every result is a value
// type; every random draw (the bootstrap) comes from a seed, so a report is reproducible.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace mechsearch {

// linearly interpolated quantile, p in [0, 1] (p = 0.5 is the median); 0 for no values
double Quantile(std::vector<double> values, double p);
inline double Median(std::vector<double> values) { return Quantile(std::move(values), 0.5); }

// ROC AUC of scores for positives against negatives (Mann-Whitney U with mid-ranks for
// ties); -1 when either class is empty
double RocAuc(const std::vector<double>& scores, const std::vector<char>& positive);

// the confidence every report uses unless told otherwise
inline constexpr double kConfidence = 0.95;

// a two-sided confidence interval [low, high]
struct Interval {
  double low = 0, high = 0;
  bool Contains(double x) const { return low <= x && x <= high; }
  double HalfWidth() const { return 0.5 * (high - low); }
};

// the standard normal's distribution function and its inverse (p in (0, 1))
double NormalCdf(double z);
double NormalQuantile(double p);
// the two-sided critical value of a confidence (1.96 for 0.95)
double NormalCritical(double confidence = kConfidence);
// Student's t distribution with dof degrees of freedom (dof > 0), and its inverse
double StudentTCdf(double t, double dof);
double StudentTQuantile(double p, double dof);

// Wilson's score interval for successes out of trials; [0, 1] for no trials. Throws
// std::invalid_argument for successes outside 0..trials.
Interval WilsonInterval(long successes, long trials, double confidence = kConfidence);
// the exact (Clopper-Pearson) interval: never below its confidence, wider than Wilson's on few
// trials; the reports' rates use it, so that a verdict on a handful of heaps stays cautious.
// [0, 1] for no trials; throws like WilsonInterval.
Interval ExactInterval(long successes, long trials, double confidence = kConfidence);

// a mean with its standard error (sample SD / sqrt(n)) and its Student t interval; for one
// value the SE is 0 and the interval the value itself, for none everything is 0
struct MeanEstimate {
  long n = 0;
  double mean = 0, sd = 0, se = 0;
  Interval ci;
};
MeanEstimate EstimateMean(const std::vector<double>& values, double confidence = kConfidence);

// the percentile bootstrap interval of the mean: `resamples` resamples drawn from `seed`
// (deterministic on every platform); the mean itself for fewer than two values
Interval BootstrapMeanInterval(const std::vector<double>& values, int resamples, uint64_t seed,
                               double confidence = kConfidence);

// a difference b - a with its standard error, interval and two-sided p-value (of "no
// difference"); n is the number of pairs for a paired difference, 0 for independent estimates
struct DifferenceEstimate {
  long n = 0;
  double difference = 0, se = 0;
  Interval ci;
  double p_value = 1;
};

// the paired difference b[i] - a[i] over matched pairs (the same heaps): its mean, SE, t
// interval and paired t test. Fewer than two pairs: an unbounded interval and p = 1; pairs
// that all differ by the same amount: that interval of zero width and the exact sign test's
// p. Throws std::invalid_argument when the sizes differ.
DifferenceEstimate PairedDifference(const std::vector<double>& a, const std::vector<double>& b,
                                    double confidence = kConfidence);

// paired success over the same heaps: b's rate - a's rate, with Agresti and Min's interval
// (Statistics in Medicine 24:729, 2005: half a pair added to each cell, so that few trials
// never look certain),
// its standard error, and McNemar's exact p-value from the discordant pairs
DifferenceEstimate PairedRateDifference(const std::vector<char>& a, const std::vector<char>& b,
                                        double confidence = kConfidence);

// McNemar's exact two-sided p-value for paired binary outcomes: `only_a` pairs where only a
// succeeded, `only_b` where only b did (a binomial test of the discordant pairs at one half)
double McNemarExactP(long only_a, long only_b);

// b - a of two independent estimates, each with its standard error (e.g. ours against a
// published figure): the normal interval and z test
DifferenceEstimate IndependentDifference(double a, double se_a, double b, double se_b,
                                         double confidence = kConfidence);

// the equivalence criterion the project uses: a difference within k standard errors of the
// difference is within noise
inline bool WithinNoise(const DifferenceEstimate& d, double k = 2) {
  return d.difference >= -k * d.se && d.difference <= k * d.se;
}

// a ratio of sums over independent units (a share of actions pooled over trials): sum(num) /
// sum(den), with its linearised (delta-method) standard error and normal interval, n units
struct RatioEstimate {
  long n = 0;
  double ratio = 0, se = 0;
  Interval ci;
};
RatioEstimate EstimateRatio(const std::vector<double>& numerators,
                            const std::vector<double>& denominators,
                            double confidence = kConfidence);

// what an interval says of a claim about the quantity it bounds
enum class Verdict { kHolds, kDoesNotHold, kCannotTell };
// "holds", "does not hold", "cannot tell with these trials"
const char* VerdictName(Verdict v);
// "x > threshold": holds when the interval lies above, does not hold when it lies at or below
Verdict VerdictAbove(const Interval& ci, double threshold);
// "low <= x <= high": holds when the interval lies inside, does not hold when it lies outside
Verdict VerdictWithin(const Interval& ci, double low, double high);
// every claim: does not hold if one does not, holds if all hold, else cannot tell; holds for
// none
Verdict VerdictAll(const std::vector<Verdict>& verdicts);

// how many units (heaps) would decide a comparison of an estimate with a threshold if the
// estimate stayed as measured and its SE shrank as 1 / sqrt(n): n (z se / |estimate -
// threshold|)^2, at least n + 1; -1 when the estimate sits on the threshold (no number would)
// or is not finite
long UnitsToDecide(long n, double estimate, double se, double threshold,
                   double confidence = kConfidence);

}  // namespace mechsearch
