// The seed's findings checked on our figures. Each part of a finding is decided by a 95%
// interval: "holds" or "does not hold" only when the interval is clear of the claim's
// threshold, else "cannot tell with these trials", with the heaps per policy and size that
// would decide it if the figures stayed as measured.
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>

#include "internal.h"
#include "mechsearch/base/random.h"

namespace mechsearch::report_internal {
namespace {

constexpr long kMostHeaps = 10'000'000;  // beyond this, "no practical number of heaps"
constexpr int kResamples = 1000;         // the line fit's resamples
constexpr int kMinSuccesses = 5;         // a mean of fewer successes decides nothing

// a finding under construction: its parts' verdicts and what its undecided parts need
struct Tally {
  std::vector<Verdict> parts;
  long heaps = 0;
  bool never = false, beyond = false, unknown = false;

  // needed: the heaps that would decide the part, kNeverDecided, kBeyondHeaps, or 0 when the
  // trials are too few to say
  void Add(Verdict v, long needed) {
    parts.push_back(v);
    if (v != Verdict::kCannotTell) return;
    never = never || needed == kNeverDecided;
    beyond = beyond || needed == kBeyondHeaps;
    unknown = unknown || needed == 0;
    heaps = std::max(heaps, needed);
  }
  Finding Close(std::string claim, std::string evidence) const {
    // evidence lists end without their last separator
    while (!evidence.empty() && (evidence.back() == ' ' || evidence.back() == ';'))
      evidence.pop_back();
    Finding f{std::move(claim), VerdictAll(parts), std::move(evidence), 0};
    if (f.verdict == Verdict::kCannotTell)
      f.heaps_to_decide = never ? kNeverDecided : unknown ? 0 : beyond ? kBeyondHeaps : heaps;
    return f;
  }
};

// "(holds)", "(does not hold)", "(cannot tell)" after a part's figures
std::string Tag(Verdict v) {
  return v == Verdict::kHolds
             ? " (holds); "
             : (v == Verdict::kDoesNotHold ? " (does not hold); " : " (cannot tell); ");
}

// the heaps at which a rate measured as p out of n would be decided against [low, high]
long HeapsToDecideRate(long n, double p, double low, double high) {
  auto decided = [&](long m) {
    const long k = std::lround(p * static_cast<double>(m));
    return VerdictWithin(ExactInterval(k, m), low, high) != Verdict::kCannotTell;
  };
  if (p == low || p == high) return kNeverDecided;
  long hi = std::max(2 * n, 2L), lo = n;
  while (!decided(hi)) {
    if (hi > kMostHeaps) return kBeyondHeaps;
    lo = hi, hi *= 2;
  }
  while (hi - lo > 1) {
    const long mid = lo + (hi - lo) / 2;
    (decided(mid) ? hi : lo) = mid;
  }
  return hi;
}

// the hull of two intervals
Interval Hull(const Interval& a, const Interval& b) {
  return {std::min(a.low, b.low), std::max(a.high, b.high)};
}

// a share of actions pooled over trials: the delta-method interval over trials, widened to
// the exact interval over the actions, so that a count of zero (or of every action) is never
// certain
struct Share {
  double value = 0, se = 0;
  Interval ci;
};
Share ShareOf(const PolicyStats& s, int TrialOutcome::*part, bool of_grasps) {
  std::vector<double> num, den;
  for (const TrialOutcome& t : s.outcomes) {
    num.push_back(t.*part);
    den.push_back(of_grasps ? t.suction + t.jaw : t.actions);
  }
  const RatioEstimate r = EstimateRatio(num, den);
  const double total_num = std::accumulate(num.begin(), num.end(), 0.0),
               total_den = std::accumulate(den.begin(), den.end(), 0.0);
  const Interval ci = Hull(r.ci, ExactInterval(std::lround(total_num), std::lround(total_den)));
  return {r.ratio, ci.HalfWidth() / NormalCritical(), ci};
}

// a draw of Student's t with dof degrees of freedom (normal beyond 30)
double StudentTDraw(Rng& rng, int dof) {
  const double z = rng.Normal();
  if (dof > 30) return z;
  double chi2 = 0;
  for (int k = 0; k < dof; ++k) chi2 += std::pow(rng.Normal(), 2);
  return z / std::sqrt(chi2 / dof);
}

// least-squares line y = a + b x: its slope and R^2
std::pair<double, double> FitLine(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n,
               my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxx = 0, sxy = 0, syy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx), sxy += (x[i] - mx) * (y[i] - my),
        syy += (y[i] - my) * (y[i] - my);
  }
  return {sxx > 0 ? sxy / sxx : 0, sxx > 0 && syy > 0 ? sxy * sxy / (sxx * syy) : 1.0};
}

// 1: mean actions Random > Preempted Random > Largest-First, at every size
void MeanActionsOrdered(const StudyReport& r, std::vector<Finding>& out) {
  Tally t;
  std::string evidence;
  for (int n : r.sizes) {
    const PolicyStats *a = r.Find("random", n), *b = r.Find("preempted-random", n),
                      *c = r.Find("largest-first", n);
    if (!a || !b || !c || !a->trials || !b->trials || !c->trials) continue;
    evidence += Fmt("N=%.0f: %.2f", n, a->mean_actions) +
                Fmt(" > %.2f > %.2f", b->mean_actions, c->mean_actions);
    std::vector<Verdict> pair_verdicts;
    for (const auto& [hi, lo] : {std::pair{a, b}, std::pair{b, c}}) {
      if (hi->successes < kMinSuccesses || lo->successes < kMinSuccesses) {
        t.Add(Verdict::kCannotTell, 0);  // too few successes for a standard error
        pair_verdicts.push_back(Verdict::kCannotTell);
        continue;
      }
      DifferenceEstimate d =
          IndependentDifference(lo->mean_actions, lo->se_actions, hi->mean_actions, hi->se_actions);
      // Student's t on the smaller sample's degrees of freedom (a conservative Welch test)
      const double dof = std::min(hi->successes, lo->successes) - 1.0;
      const double half = StudentTQuantile(0.975, dof) * d.se;
      d.ci = {d.difference - half, d.difference + half};
      const Verdict v = VerdictAbove(d.ci, 0);
      t.Add(v, UnitsToDecide(std::min(hi->trials, lo->trials), d.difference, d.se, 0));
      pair_verdicts.push_back(v);
    }
    evidence += Tag(VerdictAll(pair_verdicts));
  }
  if (!t.parts.empty())
    out.push_back(
        t.Close("Mean actions are ordered Random > Preempted Random > Largest-First", evidence));
}

// 2: success between 85% and 97% for every policy
void SuccessWithinRange(const StudyReport& r, std::vector<Finding>& out) {
  Tally t;
  std::string outside;
  double lo = 1, hi = 0;
  for (const PolicyStats& s : r.stats) {
    if (!s.trials) continue;
    lo = std::min(lo, s.success_rate), hi = std::max(hi, s.success_rate);
    const Verdict v = VerdictWithin(s.success_ci, 0.85, 0.97);
    t.Add(v,
          v == Verdict::kCannotTell ? HeapsToDecideRate(s.trials, s.success_rate, 0.85, 0.97) : 0);
    if (v != Verdict::kHolds)
      outside += s.title + Fmt(" N=%.0f: ", s.num_objects) +
                 RateText(s.success_rate, s.success_ci) + Tag(v);
  }
  if (t.parts.empty()) return;
  out.push_back(t.Close("Success is between about 85% and 97% for every policy",
                        Fmt("range %.1f%% to %.1f%%", 100 * lo, 100 * hi) +
                            (outside.empty() ? "" : "; not inside: " + outside)));
}

// 3: pushing raises success, paired over the heaps both policies ran
void PushingRaisesSuccess(const StudyReport& r, std::vector<Finding>& out) {
  Tally t;
  std::string evidence;
  for (const auto& [base, pushing] : {std::pair{"preempted-random", "preempted-random-push"},
                                      std::pair{"largest-first", "largest-first-push"}}) {
    for (int n : r.sizes) {
      const PolicyStats *a = r.Find(base, n), *b = r.Find(pushing, n);
      if (!a || !b || !a->trials || !b->trials) continue;
      std::map<int, bool> with_push;
      for (const TrialOutcome& tb : b->outcomes) with_push[tb.heap_index] = tb.success;
      std::vector<char> x, y;
      for (const TrialOutcome& ta : a->outcomes) {
        const auto it = with_push.find(ta.heap_index);
        if (it != with_push.end()) x.push_back(ta.success), y.push_back(it->second);
      }
      if (x.empty()) continue;
      const DifferenceEstimate d = PairedRateDifference(x, y);
      const Verdict v = VerdictAbove(d.ci, 0);
      t.Add(v, UnitsToDecide(d.n, d.difference, d.se, 0));
      evidence += TitleOf(pushing) +
                  Fmt(" N=%.0f: %+.1f points [%.1f, ", n, 100 * d.difference, 100 * d.ci.low) +
                  Fmt("%.1f] on %.0f shared heaps", 100 * d.ci.high, static_cast<double>(d.n)) +
                  Tag(v);
    }
  }
  if (!t.parts.empty())
    out.push_back(t.Close(
        "Pushing raises success (each policy + Pushing against the same policy without, paired "
        "over the same heaps)",
        evidence));
}

// 4: mean actions grow about linearly with heap size: the share of draws of the cells' means
// (each its SE times Student's t) whose line fit has a positive slope and R^2 >= 0.95 decides
// (>= 97.5% holds, <= 2.5% does not); more heaps shrink each draw's deviation as 1 / sqrt(heaps)
void MeanActionsLinear(const StudyReport& r, std::vector<Finding>& out) {
  if (r.sizes.size() < 3) return;
  Tally t;
  std::string evidence;
  for (const std::string& p : r.policies) {
    std::vector<const PolicyStats*> cells;
    bool too_few = false;
    for (int n : r.sizes) {
      const PolicyStats* s = r.Find(p, n);
      if (!s || !s->trials) continue;
      cells.push_back(s);
      too_few = too_few || s->successes < kMinSuccesses;
    }
    if (cells.size() < 3) continue;
    if (too_few) {
      t.Add(Verdict::kCannotTell, 0);
      evidence +=
          TitleOf(p) + Fmt(": fewer than %.0f successes at a size (cannot tell); ", kMinSuccesses);
      continue;
    }
    std::vector<double> x, y;
    long heaps = kMostHeaps;
    for (const PolicyStats* s : cells) {
      x.push_back(s->num_objects), y.push_back(s->mean_actions);
      heaps = std::min<long>(heaps, s->trials);
    }
    // each draw's deviation of every cell's mean: its SE times Student's t on its degrees of
    // freedom (a mean of few successes is uncertain beyond its SE)
    Rng rng(DeriveSeed(StableHash(p), 0x6c696e65));
    std::vector<std::vector<double>> deviation(kResamples, std::vector<double>(cells.size()));
    for (auto& row : deviation) {
      for (size_t i = 0; i < cells.size(); ++i)
        row[i] = cells[i]->se_actions * StudentTDraw(rng, cells[i]->successes - 1);
    }
    auto verdict_at = [&](double scale, std::vector<double>* r2s) {
      int linear = 0;
      for (const auto& row : deviation) {
        std::vector<double> yb(y);
        for (size_t i = 0; i < yb.size(); ++i) yb[i] += scale * row[i];
        const auto [slope, r2] = FitLine(x, yb);
        linear += slope > 0 && r2 >= 0.95;
        if (r2s) r2s->push_back(r2);
      }
      const double share = static_cast<double>(linear) / kResamples;
      return share >= 0.975 ? Verdict::kHolds
                            : (share <= 0.025 ? Verdict::kDoesNotHold : Verdict::kCannotTell);
    };
    std::vector<double> r2s;
    const Verdict v = verdict_at(1.0, &r2s);
    long needed = 0;
    if (v == Verdict::kCannotTell) {
      needed = kBeyondHeaps;
      for (long m = 2 * heaps; m <= kMostHeaps; m *= 2) {
        if (verdict_at(std::sqrt(static_cast<double>(heaps) / m), nullptr) !=
            Verdict::kCannotTell) {
          needed = m;
          break;
        }
      }
    }
    t.Add(v, needed);
    const auto [slope, r2] = FitLine(x, y);
    evidence +=
        TitleOf(p) +
        Fmt(": %.3f actions per object, R^2 %.3f [%.3f, ", slope, r2, Quantile(r2s, 0.025)) +
        Fmt("%.3f]", Quantile(r2s, 0.975)) + Tag(v);
  }
  if (!t.parts.empty())
    out.push_back(t.Close(
        "Mean actions grow about linearly with heap size (line fit R^2 >= 0.95, positive slope)",
        evidence));
}

// 5 and 6: suction chosen more often than the jaw; pushes a few percent of the actions
void PrimitiveShares(const StudyReport& r, std::vector<Finding>& out) {
  Tally suction, pushes;
  std::string suction_evidence, push_evidence;
  for (const PolicyStats& s : r.stats) {
    if (s.suction + s.jaw > 0) {
      const Share share = ShareOf(s, &TrialOutcome::suction, true);
      const Verdict v = VerdictAbove(share.ci, 0.5);
      suction.Add(v, UnitsToDecide(s.trials, share.value, share.se, 0.5));
      if (v != Verdict::kHolds)
        suction_evidence += s.title + Fmt(" N=%.0f: suction ", s.num_objects) +
                            RateText(share.value, share.ci) + " of grasps" + Tag(v);
    }
    if (s.policy.find("push") != std::string::npos && s.suction + s.jaw + s.push > 0) {
      const Share share = ShareOf(s, &TrialOutcome::push, false);
      const Verdict v = VerdictWithin(share.ci, 0.01, 0.10);
      const double bound = share.ci.Contains(0.01) ? 0.01 : 0.10;
      pushes.Add(v, UnitsToDecide(s.trials, share.value, share.se, bound));
      push_evidence +=
          s.title + Fmt(" N=%.0f: ", s.num_objects) + RateText(share.value, share.ci) + Tag(v);
    }
  }
  double all_suction = 0, all_jaw = 0, all = 0;
  for (const PolicyStats& s : r.stats)
    all_suction += s.suction, all_jaw += s.jaw, all += s.suction + s.jaw + s.push;
  if (all > 0 && !suction.parts.empty()) {
    out.push_back(suction.Close("Suction is chosen more often than parallel-jaw grasps",
                                Fmt("over all trials %.1f%% suction, %.1f%% parallel jaw; ",
                                    100 * all_suction / all, 100 * all_jaw / all) +
                                    suction_evidence));
  }
  if (!pushes.parts.empty())
    out.push_back(
        pushes.Close("Pushes are a few percent (1-10%) of the actions of the policies that push",
                     push_evidence));
}

}  // namespace

void CheckFindings(StudyReport& r) {
  // the seed's findings are claims about its five policies: they are checked on those alone
  auto seed = [](const std::string& name) {
    const SearchPolicyEntry* e = EntryOf(name);
    return e && e->seed;
  };
  StudyReport five = r;
  std::erase_if(five.policies, [&](const std::string& p) { return !seed(p); });
  std::erase_if(five.stats, [&](const PolicyStats& s) { return !seed(s.policy); });
  std::vector<Finding> findings;
  MeanActionsOrdered(five, findings);
  SuccessWithinRange(five, findings);
  PushingRaisesSuccess(five, findings);
  MeanActionsLinear(five, findings);
  PrimitiveShares(five, findings);
  r.findings = std::move(findings);
}

}  // namespace mechsearch::report_internal
