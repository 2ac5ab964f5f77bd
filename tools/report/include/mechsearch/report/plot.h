// Line plots drawn with OpenCV (no plotting library on the machines): axes with round
// ticks, axis titles with units, a legend, markers, error bars and shaded confidence bands.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace mechsearch {

// one line of a plot. Value type.
struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  std::vector<double> error;  // optional: +- error bar per point
  bool markers = true;
  bool steps = false;      // a staircase (cumulative counts) instead of straight segments
  bool reference = false;  // a reference, not a measurement: dashed, in grey
  // optional: a confidence band from band_low to band_high per point, shaded under the line
  std::vector<double> band_low, band_high;
};

struct PlotSpec {
  std::string title, x_label, y_label;
  int width = 960, height = 620;
  bool y_from_zero = true;
  bool legend_bottom_right = false;  // default: top left
  std::vector<double> x_ticks;       // empty: chosen automatically
  double y_at_least = 0;             // the y axis reaches at least this (panels on one scale)
};

// draws the plot as an RGB image (for WritePng); throws std::invalid_argument for series whose
// sizes differ
cv::Mat DrawLinePlot(const PlotSpec& spec, const std::vector<PlotSeries>& series);

// round tick positions covering [lo, hi], about `count` of them (1, 2 or 5 x 10^k apart)
std::vector<double> NiceTicks(double lo, double hi, int count);

}  // namespace mechsearch
