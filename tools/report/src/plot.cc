#include "mechsearch/report/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace mechsearch {
namespace {

// colour-blind-friendly palette (Okabe-Ito, without its yellow), then three darker colours
// for plots of more series; RGB like every image here
const cv::Scalar kColors[] = {{0, 0, 0},      {230, 159, 0},   {86, 180, 233}, {0, 158, 115},
                              {213, 94, 0},   {204, 121, 167}, {0, 114, 178},  {140, 30, 60},
                              {110, 110, 20}, {70, 40, 140}};
const cv::Scalar kReferenceColor = {110, 110, 110};
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// a dashed segment: 10 px on, 6 px off
void DashedLine(cv::Mat& img, cv::Point a, cv::Point b, cv::Scalar c) {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  for (double t = 0; t < length; t += 16) {
    const double u = std::min(t + 10, length);
    auto at = [&](double d) {
      return cv::Point(static_cast<int>(std::lround(a.x + (b.x - a.x) * d / length)),
                       static_cast<int>(std::lround(a.y + (b.y - a.y) * d / length)));
    };
    cv::line(img, at(t), at(u), c, 2, cv::LINE_AA);
  }
}

std::string TickText(double v, double step) {
  char buf[32];
  const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step)));
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

void Text(cv::Mat& img, const std::string& s, cv::Point at, double scale, int thickness = 1,
          cv::Scalar color = {30, 30, 30}) {
  cv::putText(img, s, at, kFont, scale, color, thickness, cv::LINE_AA);
}

cv::Size TextSize(const std::string& s, double scale, int thickness = 1) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &base);
}

void Marker(cv::Mat& img, cv::Point p, int kind, cv::Scalar c) {
  switch (kind % 4) {
    case 0:
      cv::circle(img, p, 5, c, cv::FILLED, cv::LINE_AA);
      break;
    case 1:
      cv::rectangle(img, p - cv::Point(4, 4), p + cv::Point(4, 4), c, cv::FILLED, cv::LINE_AA);
      break;
    case 2: {
      const std::vector<cv::Point> tri = {p + cv::Point(0, -6), p + cv::Point(5, 4),
                                          p + cv::Point(-5, 4)};
      cv::fillConvexPoly(img, tri, c, cv::LINE_AA);
      break;
    }
    default: {
      const std::vector<cv::Point> dia = {p + cv::Point(0, -6), p + cv::Point(6, 0),
                                          p + cv::Point(0, 6), p + cv::Point(-6, 0)};
      cv::fillConvexPoly(img, dia, c, cv::LINE_AA);
    }
  }
}

}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int count) {
  if (!(hi > lo)) hi = lo + 1;
  const double raw = (hi - lo) / std::max(1, count);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  }
  std::vector<double> ticks;
  for (double v = std::floor(lo / step) * step; v <= hi + 1e-9 * step; v += step) {
    if (v >= lo - 1e-9 * step) ticks.push_back(std::abs(v) < 1e-12 ? 0.0 : v);
  }
  return ticks;
}

namespace {

// the plot's data range, padded to its ticks, and where a point falls in the image
struct PlotFrame {
  cv::Rect area;  // the plot area: room for the title, tick labels and axis titles
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1, xpad = 0;
  std::vector<double> xt, yt;  // the ticks

  cv::Point operator()(double x, double y) const {
    return cv::Point(
        static_cast<int>(std::lround(area.x + (x - x0 + xpad) / (x1 - x0 + 2 * xpad) * area.width)),
        static_cast<int>(std::lround(area.y + area.height - (y - y0) / (y1 - y0) * area.height)));
  }
};

// the range of the data (errors and bands included), the ticks over it, and the area
PlotFrame FrameOf(const PlotSpec& spec, const std::vector<PlotSeries>& series) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const PlotSeries& s : series) {
    const bool band = !s.band_low.empty() || !s.band_high.empty();
    if (s.x.size() != s.y.size() || (!s.error.empty() && s.error.size() != s.y.size()) ||
        (band && (s.band_low.size() != s.y.size() || s.band_high.size() != s.y.size()))) {
      throw std::invalid_argument("plot series '" + s.label +
                                  "': x, y, error and band sizes differ");
    }
    for (size_t i = 0; i < s.x.size(); ++i) {
      const double e = s.error.empty() ? 0.0 : s.error[i];
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i] - e), y1 = std::max(y1, s.y[i] + e);
      if (band) y0 = std::min(y0, s.band_low[i]), y1 = std::max(y1, s.band_high[i]);
    }
  }
  if (x0 > x1) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (spec.y_from_zero) y0 = std::min(0.0, y0);
  y1 = std::max(y1, spec.y_at_least);
  PlotFrame f;
  f.xt = spec.x_ticks.empty() ? NiceTicks(x0, x1, 8) : spec.x_ticks;
  f.yt = NiceTicks(y0, y1 + 0.04 * (y1 - y0), 6);
  x0 = std::min(x0, f.xt.front()), x1 = std::max(x1, f.xt.back());
  y0 = std::min(y0, f.yt.front()), y1 = std::max(y1, f.yt.back());
  if (x1 == x0) x1 = x0 + 1;
  if (y1 == y0) y1 = y0 + 1;
  f.x0 = x0, f.x1 = x1, f.y0 = y0, f.y1 = y1;
  f.area = cv::Rect(90, 56, spec.width - 90 - 30, spec.height - 56 - 80);
  f.xpad = 0.03 * (x1 - x0);
  return f;
}

// grid, ticks and their labels, the frame, the title and the axis titles
void DrawAxes(cv::Mat& img, const PlotSpec& spec, const PlotFrame& f) {
  const cv::Rect& area = f.area;
  for (double v : f.yt) {
    const cv::Point p = f(f.x0 - f.xpad, v);
    cv::line(img, {area.x, p.y}, {area.x + area.width, p.y}, cv::Scalar(228, 228, 228), 1);
    const std::string s = TickText(v, f.yt.size() > 1 ? f.yt[1] - f.yt[0] : 1);
    Text(img, s, {area.x - 10 - TextSize(s, 0.5).width, p.y + 5}, 0.5);
  }
  for (double v : f.xt) {
    const cv::Point p = f(v, f.y0);
    cv::line(img, {p.x, area.y}, {p.x, area.y + area.height}, cv::Scalar(236, 236, 236), 1);
    cv::line(img, {p.x, area.y + area.height}, {p.x, area.y + area.height + 5},
             cv::Scalar(60, 60, 60), 1);
    const std::string s = TickText(v, f.xt.size() > 1 ? f.xt[1] - f.xt[0] : 1);
    Text(img, s, {p.x - TextSize(s, 0.5).width / 2, area.y + area.height + 24}, 0.5);
  }
  cv::rectangle(img, area, cv::Scalar(60, 60, 60), 1);
  // titles
  Text(img, spec.title, {(spec.width - TextSize(spec.title, 0.7, 2).width) / 2, 34}, 0.7, 2);
  Text(img, spec.x_label,
       {area.x + (area.width - TextSize(spec.x_label, 0.6).width) / 2, spec.height - 22}, 0.6);
  // the y title, rotated
  const cv::Size ts = TextSize(spec.y_label, 0.6);
  cv::Mat label(ts.height + 12, ts.width + 8, CV_8UC3, cv::Scalar(255, 255, 255));
  Text(label, spec.y_label, {4, ts.height + 4}, 0.6);
  cv::Mat rotated;
  cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int top = std::max(0, area.y + (area.height - rotated.rows) / 2);
  if (top + rotated.rows <= img.rows && 14 + rotated.cols <= img.cols)
    rotated.copyTo(img(cv::Rect(14, top, rotated.cols, rotated.rows)));
}

cv::Scalar ColourOf(const PlotSeries& s, size_t k) {
  return s.reference ? kReferenceColor : kColors[k % std::size(kColors)];
}

// the bands, each blended on its own, so that overlaps mix and every line stays on top
void DrawBands(cv::Mat& img, const PlotFrame& f, const std::vector<PlotSeries>& series) {
  for (size_t k = 0; k < series.size(); ++k) {
    const PlotSeries& s = series[k];
    if (s.band_low.empty()) continue;
    // the upper edge forwards and the lower edge back, each a staircase for a step series
    std::vector<cv::Point> outline;
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (s.steps && i > 0) outline.push_back(f(s.x[i], s.band_high[i - 1]));
      outline.push_back(f(s.x[i], s.band_high[i]));
    }
    for (size_t i = s.x.size(); i-- > 0;) {
      outline.push_back(f(s.x[i], s.band_low[i]));
      if (s.steps && i > 0) outline.push_back(f(s.x[i], s.band_low[i - 1]));
    }
    cv::Mat shaded = img.clone();
    cv::fillPoly(shaded, std::vector<std::vector<cv::Point>>{outline}, ColourOf(s, k), cv::LINE_AA);
    cv::addWeighted(shaded, 0.18, img, 0.82, 0, img);
  }
}

// each series' lines (dashed for a reference, a staircase for steps), error bars and markers
void DrawSeries(cv::Mat& img, const PlotFrame& f, const std::vector<PlotSeries>& series) {
  for (size_t k = 0; k < series.size(); ++k) {
    const PlotSeries& s = series[k];
    const cv::Scalar c = ColourOf(s, k);
    for (size_t i = 0; i + 1 < s.x.size(); ++i) {
      if (s.reference) {
        DashedLine(img, f(s.x[i], s.y[i]), f(s.x[i + 1], s.y[i + 1]), c);
      } else if (s.steps) {
        const cv::Point corner = f(s.x[i + 1], s.y[i]);
        cv::line(img, f(s.x[i], s.y[i]), corner, c, 2, cv::LINE_AA);
        cv::line(img, corner, f(s.x[i + 1], s.y[i + 1]), c, 2, cv::LINE_AA);
      } else {
        cv::line(img, f(s.x[i], s.y[i]), f(s.x[i + 1], s.y[i + 1]), c, 2, cv::LINE_AA);
      }
    }
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!s.error.empty() && s.error[i] > 0) {
        const cv::Point lo = f(s.x[i], s.y[i] - s.error[i]), hi = f(s.x[i], s.y[i] + s.error[i]);
        cv::line(img, lo, hi, c, 1, cv::LINE_AA);
        cv::line(img, lo - cv::Point(5, 0), lo + cv::Point(5, 0), c, 1, cv::LINE_AA);
        cv::line(img, hi - cv::Point(5, 0), hi + cv::Point(5, 0), c, 1, cv::LINE_AA);
      }
      if (s.markers) Marker(img, f(s.x[i], s.y[i]), static_cast<int>(k), c);
    }
  }
}

// the legend inside the plot area, in the corner asked for
void DrawLegend(cv::Mat& img, const PlotSpec& spec, const cv::Rect& area,
                const std::vector<PlotSeries>& series) {
  int widest = 0;
  for (const PlotSeries& s : series) widest = std::max(widest, TextSize(s.label, 0.5).width);
  const int row = 22;
  const cv::Size box_size(widest + 60, row * static_cast<int>(series.size()) + 10);
  const cv::Point corner = spec.legend_bottom_right
                               ? cv::Point(area.x + area.width - 12 - box_size.width,
                                           area.y + area.height - 12 - box_size.height)
                               : cv::Point(area.x + 12, area.y + 12);
  const cv::Rect box(corner, box_size);
  if (!series.empty()) {
    cv::rectangle(img, box, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(img, box, cv::Scalar(180, 180, 180), 1);
  }
  for (size_t k = 0; k < series.size(); ++k) {
    const cv::Scalar c = ColourOf(series[k], k);
    const int y = box.y + 16 + row * static_cast<int>(k);
    if (series[k].reference)
      DashedLine(img, {box.x + 8, y}, {box.x + 40, y}, c);
    else
      cv::line(img, {box.x + 8, y}, {box.x + 40, y}, c, 2, cv::LINE_AA);
    if (series[k].markers) Marker(img, {box.x + 24, y}, static_cast<int>(k), c);
    Text(img, series[k].label, {box.x + 48, y + 5}, 0.5);
  }
}

}  // namespace

cv::Mat DrawLinePlot(const PlotSpec& spec, const std::vector<PlotSeries>& series) {
  const PlotFrame frame = FrameOf(spec, series);
  cv::Mat img(spec.height, spec.width, CV_8UC3, cv::Scalar(255, 255, 255));
  DrawAxes(img, spec, frame);
  DrawBands(img, frame, series);
  DrawSeries(img, frame, series);
  DrawLegend(img, spec, frame.area, series);
  return img;
}

}  // namespace mechsearch
