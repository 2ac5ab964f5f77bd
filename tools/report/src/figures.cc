// The report's plots: Fig. 4A (mean actions against heap size, one run or two side by side)
// and Fig. 4B (cumulative successful extractions with 95% bands).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "internal.h"
#include "mechsearch/report/plot.h"
#include "mechsearch/sim/image_io.h"

namespace mechsearch::report_internal {

namespace fs = std::filesystem;

namespace {

// Fig. 4A: mean actions against heap size
cv::Mat Fig4aImage(const StudyReport& r, const std::string& title, double y_at_least) {
  std::vector<PlotSeries> series;
  for (const std::string& p : r.policies) {
    PlotSeries s;
    s.label = TitleOf(p);
    for (int n : r.sizes) {
      const PolicyStats* st = r.Find(p, n);
      if (!st || !st->successes) continue;
      s.x.push_back(n), s.y.push_back(st->mean_actions), s.error.push_back(st->se_actions);
    }
    series.push_back(s);
  }
  // the human's mean, a level line: it was measured once, not per heap size
  PlotSeries human;
  human.label = Fmt("Human supervisor (seed, physical robot): %.2f", kHumanMeanActions);
  human.markers = false;
  human.reference = true;
  human.x = {static_cast<double>(*std::min_element(r.sizes.begin(), r.sizes.end())),
             static_cast<double>(*std::max_element(r.sizes.begin(), r.sizes.end()))};
  human.y = {kHumanMeanActions, kHumanMeanActions};
  series.push_back(human);
  PlotSpec spec;
  spec.title = title;
  spec.x_label = "heap size N (objects)";
  spec.y_label = "mean actions";
  spec.x_ticks.assign(r.sizes.begin(), r.sizes.end());
  std::sort(spec.x_ticks.begin(), spec.x_ticks.end());
  spec.y_at_least = y_at_least;
  return DrawLinePlot(spec, series);
}

}  // namespace

void DrawFig4a(const StudyReport& r, const fs::path& file) {
  WritePng(file, Fig4aImage(r,
                            "Mean actions to extract the target (successful trials, +- "
                            "standard error)",
                            0));
}

namespace {

// the highest mean actions plus its error bar of a run
double HighestMeanActions(const StudyReport& r) {
  double top = 0;
  for (const PolicyStats& s : r.stats) {
    if (s.successes) top = std::max(top, s.mean_actions + s.se_actions);
  }
  return top;
}

}  // namespace

// Fig. 4A of two runs side by side on one y scale, each panel titled by its simulator
void DrawFig4aBoth(const StudyReport& a, const StudyReport& b, const fs::path& file) {
  const double top = std::max(HighestMeanActions(a), HighestMeanActions(b));
  cv::Mat both;
  cv::hconcat(Fig4aImage(a, "Mean actions, " + a.simulator + " simulator (+- s.e.)", top),
              Fig4aImage(b, "Mean actions, " + b.simulator + " simulator (+- s.e.)", top), both);
  WritePng(file, both);
}

// Fig. 4B: cumulative successful extractions against actions, for one size
void DrawFig4b(const StudyReport& r, int n_mid, const fs::path& file) {
  std::vector<PlotSeries> series;
  for (const std::string& p : r.policies) {
    const PolicyStats* st = r.Find(p, n_mid);
    PlotSeries s;
    s.label = TitleOf(p);
    s.markers = false;
    s.steps = true;
    int count = 0;
    size_t i = 0;
    for (int k = 0; k <= 2 * n_mid; ++k) {
      while (st && i < st->success_actions.size() && st->success_actions[i] <= k) ++count, ++i;
      s.x.push_back(k), s.y.push_back(count);
      // the band: the exact 95% interval of the share solved within k, in trials
      const int trials = st ? st->trials : 0;
      const Interval ci = ExactInterval(count, trials);
      s.band_low.push_back(ci.low * trials), s.band_high.push_back(ci.high * trials);
    }
    series.push_back(s);
  }
  PlotSpec spec;
  const PolicyStats* any = r.Find(r.policies.front(), n_mid);
  spec.title = "Cumulative successful extractions, N = " + std::to_string(n_mid) + " (" +
               std::to_string(any ? any->trials : 0) + " heaps per policy, 95% bands)";
  spec.x_label = "number of actions";
  spec.y_label = "successful extractions";
  spec.legend_bottom_right = true;
  WritePng(file, DrawLinePlot(spec, series));
}

}  // namespace mechsearch::report_internal
