#include "mechsearch/base/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>

#include "mechsearch/base/random.h"

namespace mechsearch {

double Quantile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double x = std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(x);
  const double f = x - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

double RocAuc(const std::vector<double>& scores, const std::vector<char>& positive) {
  // rank sum of the positives, tied scores sharing their mid-rank
  std::vector<size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return scores[a] < scores[b]; });
  double rank_sum = 0;
  size_t npos = 0;
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j < order.size() && scores[order[j]] == scores[order[i]]) ++j;
    const double mid = 0.5 * static_cast<double>(i + 1 + j);
    for (size_t k = i; k < j; ++k) {
      if (positive[order[k]]) rank_sum += mid, ++npos;
    }
    i = j;
  }
  const size_t nneg = scores.size() - npos;
  if (npos == 0 || nneg == 0) return -1;
  const double np = static_cast<double>(npos), nn = static_cast<double>(nneg);
  return (rank_sum - np * (np + 1) / 2) / (np * nn);
}

}  // namespace mechsearch

// the interval and test functions below keep to <cmath>; lgamma_r is glibc's reentrant
// lgamma (std::lgamma writes the global signgam)
namespace mechsearch {
namespace {

double LogGamma(double x) {
  int sign = 0;
  return ::lgamma_r(x, &sign);
}

// the regularized incomplete beta I_x(a, b) by its continued fraction (modified Lentz)
double IncompleteBetaFraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300, kEps = 1e-15;
  double c = 1, d = 1 - (a + b) * x / (a + 1);
  d = 1 / (std::abs(d) < kTiny ? kTiny : d);
  double h = d;
  for (int m = 1; m <= 500; ++m) {
    const double m2 = 2.0 * m;
    // the even step, then the odd one
    for (const double coefficient : {m * (b - m) * x / ((a + m2 - 1) * (a + m2)),
                                     -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1))}) {
      d = 1 + coefficient * d;
      d = 1 / (std::abs(d) < kTiny ? kTiny : d);
      c = 1 + coefficient / c;
      if (std::abs(c) < kTiny) c = kTiny;
      h *= d * c;
    }
    if (std::abs(d * c - 1) < kEps) break;
  }
  return h;
}

double RegularizedIncompleteBeta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front =
      std::exp(LogGamma(a + b) - LogGamma(a) - LogGamma(b) + a * std::log(x) + b * std::log1p(-x));
  // the fraction converges fast on the side of the mean
  if (x < (a + 1) / (a + b + 2)) return front * IncompleteBetaFraction(a, b, x) / a;
  return 1 - front * IncompleteBetaFraction(b, a, 1 - x) / b;
}

// the x in [lo, hi] where an increasing f crosses p, by bisection to double precision
template <typename F>
double Invert(F f, double p, double lo, double hi) {
  for (int i = 0; i < 200 && hi - lo > 1e-15 * std::max(1.0, std::abs(lo)); ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

void CheckConfidence(double confidence) {
  if (!(confidence > 0 && confidence < 1))
    throw std::invalid_argument("confidence " + std::to_string(confidence) + " outside (0, 1)");
}

}  // namespace

double NormalCdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }

double NormalQuantile(double p) {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("normal quantile of p outside (0, 1)");
  return Invert(NormalCdf, p, -40, 40);
}

double NormalCritical(double confidence) {
  CheckConfidence(confidence);
  return NormalQuantile(0.5 + 0.5 * confidence);
}

double StudentTCdf(double t, double dof) {
  if (!(dof > 0)) throw std::invalid_argument("Student t with degrees of freedom <= 0");
  const double tail = 0.5 * RegularizedIncompleteBeta(0.5 * dof, 0.5, dof / (dof + t * t));
  return t >= 0 ? 1 - tail : tail;
}

double StudentTQuantile(double p, double dof) {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("t quantile of p outside (0, 1)");
  // a bracket wide enough for one degree of freedom at p = 1e-12
  return Invert([dof](double t) { return StudentTCdf(t, dof); }, p, -1e13, 1e13);
}

Interval WilsonInterval(long k, long n, double confidence) {
  if (n < 0 || k < 0 || k > n)
    throw std::invalid_argument("Wilson interval of " + std::to_string(k) + " successes in " +
                                std::to_string(n) + " trials");
  if (n == 0) return {0, 1};
  const double z = NormalCritical(confidence), nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn, z2 = z * z;
  const double denominator = 1 + z2 / nn;
  const double centre = (p + z2 / (2 * nn)) / denominator;
  const double half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / denominator;
  // the bounds are exact at no success and at every success
  return {k == 0 ? 0.0 : std::max(0.0, centre - half), k == n ? 1.0 : std::min(1.0, centre + half)};
}

Interval ExactInterval(long k, long n, double confidence) {
  CheckConfidence(confidence);
  const Interval wilson = WilsonInterval(k, n, confidence);  // checks the counts
  if (n == 0) return wilson;
  const double tail = 0.5 * (1 - confidence), kk = static_cast<double>(k),
               nn = static_cast<double>(n);
  // the beta quantiles: P(X >= k | low) = tail and P(X <= k | high) = tail
  auto beta_quantile = [](double p, double a, double b) {
    return Invert([&](double x) { return RegularizedIncompleteBeta(a, b, x); }, p, 0.0, 1.0);
  };
  return {k == 0 ? 0.0 : beta_quantile(tail, kk, nn - kk + 1),
          k == n ? 1.0 : beta_quantile(1 - tail, kk + 1, nn - kk)};
}

MeanEstimate EstimateMean(const std::vector<double>& v, double confidence) {
  CheckConfidence(confidence);
  MeanEstimate e;
  e.n = static_cast<long>(v.size());
  if (v.empty()) return e;
  e.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(e.n);
  e.ci = {e.mean, e.mean};
  if (e.n < 2) return e;
  double ss = 0;
  for (double x : v) ss += (x - e.mean) * (x - e.mean);
  e.sd = std::sqrt(ss / static_cast<double>(e.n - 1));
  e.se = e.sd / std::sqrt(static_cast<double>(e.n));
  const double t = StudentTQuantile(0.5 + 0.5 * confidence, static_cast<double>(e.n - 1));
  e.ci = {e.mean - t * e.se, e.mean + t * e.se};
  return e;
}

Interval BootstrapMeanInterval(const std::vector<double>& v, int resamples, uint64_t seed,
                               double confidence) {
  CheckConfidence(confidence);
  if (resamples < 1) throw std::invalid_argument("bootstrap with fewer than one resample");
  const MeanEstimate plain = EstimateMean(v, confidence);
  if (v.size() < 2) return {plain.mean, plain.mean};
  // each resample's mean, drawn with replacement from the seed's stream
  Rng rng(seed);
  std::vector<double> means(static_cast<size_t>(resamples));
  for (double& m : means) {
    double sum = 0;
    for (size_t i = 0; i < v.size(); ++i) sum += v[rng.Index(v.size())];
    m = sum / static_cast<double>(v.size());
  }
  const double alpha = 1 - confidence;
  return {Quantile(means, 0.5 * alpha), Quantile(means, 1 - 0.5 * alpha)};
}

DifferenceEstimate PairedDifference(const std::vector<double>& a, const std::vector<double>& b,
                                    double confidence) {
  if (a.size() != b.size())
    throw std::invalid_argument("paired difference of " + std::to_string(a.size()) +
                                " values against " + std::to_string(b.size()));
  std::vector<double> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) d[i] = b[i] - a[i];
  const MeanEstimate m = EstimateMean(d, confidence);
  DifferenceEstimate e{m.n, m.mean, m.se, m.ci, 1.0};
  if (m.n < 2) {
    // one pair or none says nothing of the spread: an unbounded interval
    e.se = std::numeric_limits<double>::infinity();
    e.ci = {-e.se, e.se};
  } else if (m.se > 0) {
    e.p_value = 2 * StudentTCdf(-std::abs(m.mean) / m.se, static_cast<double>(m.n - 1));
  } else if (m.mean != 0) {
    // every pair differs by the same amount: the exact sign test, as the t test cannot
    e.p_value = std::min(1.0, 2 * std::pow(0.5, static_cast<double>(m.n)));
  }
  return e;
}

double McNemarExactP(long only_a, long only_b) {
  if (only_a < 0 || only_b < 0) throw std::invalid_argument("McNemar of negative counts");
  const long m = only_a + only_b, k = std::min(only_a, only_b);
  if (m == 0) return 1;
  // twice the lower binomial tail at one half, summed in log space
  double tail = 0;
  const double log_half = static_cast<double>(m) * std::log(0.5);
  for (long i = 0; i <= k; ++i) {
    tail += std::exp(LogGamma(m + 1.0) - LogGamma(i + 1.0) - LogGamma(m - i + 1.0) + log_half);
  }
  return std::min(1.0, 2 * tail);
}

DifferenceEstimate PairedRateDifference(const std::vector<char>& a, const std::vector<char>& b,
                                        double confidence) {
  if (a.size() != b.size())
    throw std::invalid_argument("paired rates of " + std::to_string(a.size()) + " trials against " +
                                std::to_string(b.size()));
  std::vector<double> x(a.size()), y(b.size());
  long only_a = 0, only_b = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    x[i] = a[i] ? 1 : 0, y[i] = b[i] ? 1 : 0;
    only_a += a[i] && !b[i], only_b += b[i] && !a[i];
  }
  DifferenceEstimate e = PairedDifference(x, y, confidence);
  e.p_value = McNemarExactP(only_a, only_b);
  // Agresti and Min's interval: half a pair added to each cell, so that no discordant pair
  // (every heap solved by both, or by neither) is not read as certainty
  const double m = static_cast<double>(a.size()) + 2;
  const double pa = (static_cast<double>(only_a) + 0.5) / m,
               pb = (static_cast<double>(only_b) + 0.5) / m;
  const double centre = pb - pa;
  e.se = std::sqrt(std::max(0.0, (pa + pb - centre * centre) / m));
  const double z = NormalCritical(confidence);
  e.ci = {std::max(-1.0, centre - z * e.se), std::min(1.0, centre + z * e.se)};
  return e;
}

DifferenceEstimate IndependentDifference(double a, double se_a, double b, double se_b,
                                         double confidence) {
  if (!(se_a >= 0) || !(se_b >= 0))
    throw std::invalid_argument("a difference with a negative or NaN standard error");
  const double z = NormalCritical(confidence);
  DifferenceEstimate e;
  e.difference = b - a;
  e.se = std::hypot(se_a, se_b);
  e.ci = {e.difference - z * e.se, e.difference + z * e.se};
  e.p_value =
      e.se > 0 ? 2 * NormalCdf(-std::abs(e.difference) / e.se) : (e.difference == 0 ? 1.0 : 0.0);
  return e;
}

RatioEstimate EstimateRatio(const std::vector<double>& num, const std::vector<double>& den,
                            double confidence) {
  if (num.size() != den.size())
    throw std::invalid_argument("a ratio of " + std::to_string(num.size()) + " numerators and " +
                                std::to_string(den.size()) + " denominators");
  RatioEstimate e;
  e.n = static_cast<long>(num.size());
  const double sum_num = std::accumulate(num.begin(), num.end(), 0.0),
               sum_den = std::accumulate(den.begin(), den.end(), 0.0);
  if (sum_den == 0) return e;
  e.ratio = sum_num / sum_den;
  e.ci = {e.ratio, e.ratio};
  if (e.n < 2) return e;
  // the linearised variance: the spread of num - ratio den over the units
  double ss = 0;
  for (size_t i = 0; i < num.size(); ++i) ss += std::pow(num[i] - e.ratio * den[i], 2);
  const double nn = static_cast<double>(e.n);
  e.se = std::sqrt(ss * nn / (nn - 1)) / sum_den;
  const double z = NormalCritical(confidence);
  e.ci = {e.ratio - z * e.se, e.ratio + z * e.se};
  return e;
}

const char* VerdictName(Verdict v) {
  switch (v) {
    case Verdict::kHolds:
      return "holds";
    case Verdict::kDoesNotHold:
      return "does not hold";
    case Verdict::kCannotTell:
      break;
  }
  return "cannot tell with these trials";
}

Verdict VerdictAbove(const Interval& ci, double threshold) {
  if (ci.low > threshold) return Verdict::kHolds;
  if (ci.high <= threshold) return Verdict::kDoesNotHold;
  return Verdict::kCannotTell;
}

Verdict VerdictWithin(const Interval& ci, double low, double high) {
  if (ci.low >= low && ci.high <= high) return Verdict::kHolds;
  if (ci.high < low || ci.low > high) return Verdict::kDoesNotHold;
  return Verdict::kCannotTell;
}

Verdict VerdictAll(const std::vector<Verdict>& verdicts) {
  Verdict all = Verdict::kHolds;
  for (Verdict v : verdicts) {
    if (v == Verdict::kDoesNotHold) return v;
    if (v == Verdict::kCannotTell) all = v;
  }
  return all;
}

long UnitsToDecide(long n, double estimate, double se, double threshold, double confidence) {
  if (!std::isfinite(estimate) || !std::isfinite(se)) return -1;
  const double distance = std::abs(estimate - threshold);
  if (distance == 0) return -1;
  const double z = NormalCritical(confidence);
  const double needed = std::ceil(static_cast<double>(n) * std::pow(z * se / distance, 2));
  return std::max(static_cast<long>(std::min(needed, 1e15)), n + 1);
}

}  // namespace mechsearch
