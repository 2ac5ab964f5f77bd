// Shared statistics: quantiles interpolate, ROC AUC ranks with ties, and the intervals, tests
// and verdicts agree with textbook values.
#include <cmath>
#include <numbers>
#include <stdexcept>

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

TEST(Statistics, NormalAndStudentTMatchTheirTables) {
  EXPECT_NEAR(NormalCritical(0.95), 1.959964, 1e-6);
  EXPECT_NEAR(NormalCritical(0.99), 2.575829, 1e-6);
  EXPECT_NEAR(NormalCdf(1.0), 0.841345, 1e-6);
  EXPECT_NEAR(StudentTQuantile(0.975, 10), 2.228139, 1e-6);
  EXPECT_NEAR(StudentTQuantile(0.975, 30), 2.042272, 1e-6);
  // one degree of freedom is Cauchy, two have a closed form
  EXPECT_NEAR(StudentTCdf(3.0, 1), 0.5 + std::atan(3.0) / std::numbers::pi, 1e-12);
  EXPECT_NEAR(StudentTCdf(-1.5, 2), 0.5 - 1.5 / (2 * std::sqrt(1.5 * 1.5 + 2)), 1e-12);
  EXPECT_NEAR(StudentTQuantile(0.975, 1), 12.706205, 1e-5);
  EXPECT_THROW(StudentTCdf(1, 0), std::invalid_argument);
  EXPECT_THROW(NormalCritical(1.0), std::invalid_argument);
}

TEST(Statistics, WilsonIntervalMatchesKnownCases) {
  // Newcombe (1998), Table I: 81 of 263 and the extremes
  const Interval a = WilsonInterval(81, 263);
  EXPECT_NEAR(a.low, 0.2553, 1e-4);
  EXPECT_NEAR(a.high, 0.3662, 1e-4);
  const Interval b = WilsonInterval(8, 10);
  EXPECT_NEAR(b.low, 0.4902, 1e-4);
  EXPECT_NEAR(b.high, 0.9433, 1e-4);
  const Interval none = WilsonInterval(0, 10), all = WilsonInterval(10, 10);
  EXPECT_EQ(none.low, 0.0);
  EXPECT_NEAR(none.high, 0.2775, 1e-4);
  EXPECT_EQ(all.high, 1.0);
  EXPECT_NEAR(all.low, 0.7225, 1e-4);
  // no trials say nothing; impossible counts are refused
  EXPECT_EQ(WilsonInterval(0, 0).low, 0.0);
  EXPECT_EQ(WilsonInterval(0, 0).high, 1.0);
  EXPECT_THROW(WilsonInterval(5, 4), std::invalid_argument);
  EXPECT_THROW(WilsonInterval(-1, 4), std::invalid_argument);
}

TEST(Statistics, ExactIntervalIsClopperPearson) {
  const Interval a = ExactInterval(8, 10);
  EXPECT_NEAR(a.low, 0.4439, 1e-4);
  EXPECT_NEAR(a.high, 0.9748, 1e-4);
  // all or none: the bound is alpha/2 to the power 1/n
  EXPECT_EQ(ExactInterval(4, 4).high, 1.0);
  EXPECT_NEAR(ExactInterval(4, 4).low, std::pow(0.025, 0.25), 1e-9);
  EXPECT_NEAR(ExactInterval(0, 10).high, 1 - std::pow(0.025, 0.1), 1e-9);
  // 2 of 4 cannot rule out 85%, where Wilson's bound sits on it
  EXPECT_GT(ExactInterval(2, 4).high, 0.9);
  // it contains Wilson's interval on few trials
  EXPECT_LE(ExactInterval(3, 7).low, WilsonInterval(3, 7).low);
  EXPECT_GE(ExactInterval(3, 7).high, WilsonInterval(3, 7).high);
  EXPECT_THROW(ExactInterval(3, 2), std::invalid_argument);
}

TEST(Statistics, MeanHasItsStandardErrorAndTInterval) {
  const MeanEstimate m = EstimateMean({1, 2, 3, 4});
  EXPECT_EQ(m.n, 4);
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_NEAR(m.se, std::sqrt(5.0 / 3.0) / 2, 1e-12);
  EXPECT_NEAR(m.ci.high - m.mean, 3.182446 * m.se, 1e-5);
  const MeanEstimate one = EstimateMean({7});
  EXPECT_EQ(one.se, 0.0);
  EXPECT_EQ(one.ci.low, 7.0);
  EXPECT_EQ(EstimateMean({}).n, 0);
}

TEST(Statistics, BootstrapIntervalIsSeededAndCoversTheMean) {
  std::vector<double> v;
  for (int i = 0; i < 200; ++i) v.push_back(std::sqrt(i) + (i % 7));
  const Interval a = BootstrapMeanInterval(v, 2000, 42), b = BootstrapMeanInterval(v, 2000, 42);
  EXPECT_EQ(a.low, b.low);
  EXPECT_EQ(a.high, b.high);
  const MeanEstimate m = EstimateMean(v);
  EXPECT_TRUE(a.Contains(m.mean));
  // the percentile interval is close to the normal one for a mean of 200 values
  EXPECT_NEAR(a.HalfWidth(), 1.96 * m.se, 0.15 * 1.96 * m.se);
  // another seed, other resamples
  const Interval c = BootstrapMeanInterval(v, 2000, 43);
  EXPECT_TRUE(c.low != a.low || c.high != a.high);
}

TEST(Statistics, PairedDifferenceIsAPairedTTest) {
  // differences 1, 2, 3: mean 2, SE 1 / sqrt(3), t = 2 sqrt(3) on 2 degrees of freedom
  const DifferenceEstimate d = PairedDifference({1, 2, 3}, {2, 4, 6});
  EXPECT_DOUBLE_EQ(d.difference, 2.0);
  EXPECT_NEAR(d.se, 1 / std::sqrt(3.0), 1e-12);
  const double t = 2 * std::sqrt(3.0);
  EXPECT_NEAR(d.p_value, 2 * (0.5 - t / (2 * std::sqrt(t * t + 2))), 1e-10);
  EXPECT_THROW(PairedDifference({1}, {1, 2}), std::invalid_argument);
  // the same values: no difference at all
  EXPECT_EQ(PairedDifference({1, 2}, {1, 2}).p_value, 1.0);
}

TEST(Statistics, McNemarCountsOnlyTheDiscordantPairs) {
  EXPECT_NEAR(McNemarExactP(1, 9), 2 * 11.0 / 1024, 1e-14);
  EXPECT_DOUBLE_EQ(McNemarExactP(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(McNemarExactP(5, 5), 1.0);
  // 3 of 4 pairs where only b succeeded, the concordant ones do not count
  const DifferenceEstimate d = PairedRateDifference({1, 1, 0, 0, 0, 1}, {1, 0, 1, 1, 1, 1});
  EXPECT_NEAR(d.difference, 2.0 / 6, 1e-12);
  EXPECT_DOUBLE_EQ(d.p_value, McNemarExactP(1, 3));
  // Agresti-Min: (3.5 - 1.5) / 8 +- 1.96 sqrt(((1.5 + 3.5) / 8 - 0.25^2) / 8)
  const double half = NormalCritical() * std::sqrt((5.0 / 8 - 0.0625) / 8);
  EXPECT_NEAR(d.ci.low, 0.25 - half, 1e-12);
  EXPECT_NEAR(d.ci.high, 0.25 + half, 1e-12);
  // four heaps every one solved by both: no difference seen, and none ruled out
  const DifferenceEstimate same = PairedRateDifference({1, 1, 1, 1}, {1, 1, 1, 1});
  EXPECT_EQ(same.difference, 0.0);
  EXPECT_LT(same.ci.low, -0.2);
  EXPECT_GT(same.ci.high, 0.2);
}

TEST(Statistics, IndependentDifferenceAndTheNoiseCriterion) {
  // ours 85.2% of 1000 against a published 88.8% of 1000
  const double se_a = std::sqrt(0.888 * 0.112 / 1000), se_b = std::sqrt(0.852 * 0.148 / 1000);
  const DifferenceEstimate d = IndependentDifference(0.888, se_a, 0.852, se_b);
  EXPECT_NEAR(d.difference, -0.036, 1e-12);
  EXPECT_NEAR(d.se, std::hypot(se_a, se_b), 1e-15);
  EXPECT_NEAR(d.p_value, 2 * NormalCdf(-0.036 / d.se), 1e-12);
  EXPECT_FALSE(WithinNoise(d));  // 2.4 standard errors
  EXPECT_TRUE(WithinNoise(IndependentDifference(0.888, se_a, 0.870, se_b)));
  EXPECT_THROW(IndependentDifference(0, -1, 0, 1), std::invalid_argument);
}

TEST(Statistics, RatioOfSumsHasTheDeltaMethodError) {
  // equal denominators: the ratio is a mean of num / den and its SE that mean's
  const RatioEstimate r = EstimateRatio({1, 2, 3, 4}, {10, 10, 10, 10});
  EXPECT_DOUBLE_EQ(r.ratio, 0.25);
  EXPECT_NEAR(r.se, EstimateMean({0.1, 0.2, 0.3, 0.4}).se, 1e-12);
  EXPECT_EQ(EstimateRatio({0}, {0}).ratio, 0.0);
  EXPECT_THROW(EstimateRatio({1}, {1, 2}), std::invalid_argument);
}

TEST(Statistics, VerdictsSayCannotTellWhenTheIntervalStraddles) {
  EXPECT_EQ(VerdictAbove({0.2, 0.4}, 0.1), Verdict::kHolds);
  EXPECT_EQ(VerdictAbove({-0.3, -0.1}, 0.0), Verdict::kDoesNotHold);
  EXPECT_EQ(VerdictAbove({-0.1, 0.1}, 0.0), Verdict::kCannotTell);
  // 4 trials of 4 successes cannot place a rate within 85-97%
  EXPECT_EQ(VerdictWithin(WilsonInterval(4, 4), 0.85, 0.97), Verdict::kCannotTell);
  EXPECT_EQ(VerdictWithin(WilsonInterval(900, 1000), 0.85, 0.97), Verdict::kHolds);
  EXPECT_EQ(VerdictWithin(WilsonInterval(600, 1000), 0.85, 0.97), Verdict::kDoesNotHold);
  EXPECT_EQ(VerdictAll({Verdict::kHolds, Verdict::kCannotTell}), Verdict::kCannotTell);
  EXPECT_EQ(VerdictAll({Verdict::kCannotTell, Verdict::kDoesNotHold}), Verdict::kDoesNotHold);
  EXPECT_EQ(VerdictAll({}), Verdict::kHolds);
  EXPECT_STREQ(VerdictName(Verdict::kCannotTell), "cannot tell with these trials");
}

TEST(Statistics, UnitsToDecideScaleWithTheSquareOfTheError) {
  // an estimate z/2 standard errors from the threshold needs four times the units
  EXPECT_NEAR(UnitsToDecide(100, 0.5, 0.2 / NormalCritical(), 0.4), 400, 1);
  EXPECT_EQ(UnitsToDecide(4, 0.9, 0.15, 0.9), -1);
  EXPECT_GT(UnitsToDecide(4, 0.75, 0.2, 0.85), 4);
}

}  // namespace
}  // namespace mechsearch
