#include "mechsearch/perception/recognition.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace mechsearch {
namespace {

// hue carries the colour: shading scales a pixel and highlights add white, which leaves hue
// alone but moves saturation. Objects' hues are drawn at random, so a heap of 15 often holds
// another within a few degrees of the target's: 2-degree hue bins and 8 saturation bins
// (with the target also seen turned at random, target_views.h) halve the wrong choices of
// 4-degree bins and 4 saturation bins at the same recall (docs/perception.md)
constexpr int kHueBins = 180;
constexpr int kSatBins = 8;
constexpr int kBins = kHueBins * kSatBins;

// hue bin (0..89) and saturation bin of an RGB pixel; false when too dark or grey for a hue
bool HueSat(const unsigned char* px, int& hb, int& sb) {
  const int r = px[0], g = px[1], b = px[2];
  const int mx = std::max({r, g, b}), mn = std::min({r, g, b});
  const int chroma = mx - mn;
  if (mx < 20 || chroma < 8) return false;
  // hue in [0, 6) sextants
  double h;
  if (mx == r) {
    h = static_cast<double>(g - b) / chroma;
    if (h < 0) h += 6.0;
  } else if (mx == g) {
    h = static_cast<double>(b - r) / chroma + 2.0;
  } else {
    h = static_cast<double>(r - g) / chroma + 4.0;
  }
  hb = std::min(kHueBins - 1, static_cast<int>(h * (kHueBins / 6.0)));
  sb = std::min(kSatBins - 1, chroma * kSatBins / (mx + 1));
  return true;
}

// per-instance sums gathered in one pass
struct Accumulator {
  std::vector<float> hist = std::vector<float>(kBins, 0.0f);
  int pixels = 0, coloured = 0;
  double su = 0, sv = 0, suu = 0, svv = 0, suv = 0;
  double area_m2 = 0, scale_sum = 0;  // (z/f)^2 summed over valid depth, and their count
  int depth_pixels = 0;
};

// smooths (circular in hue) and normalises a histogram
void Finalise(std::vector<float>& h) {
  std::vector<float> t(h.size(), 0.0f);
  for (int s = 0; s < kSatBins; ++s) {
    for (int b = 0; b < kHueBins; ++b) {
      const int l = (b + kHueBins - 1) % kHueBins, r = (b + 1) % kHueBins;
      t[static_cast<size_t>(s * kHueBins + b)] = 0.25f * h[static_cast<size_t>(s * kHueBins + l)] +
                                                 0.5f * h[static_cast<size_t>(s * kHueBins + b)] +
                                                 0.25f * h[static_cast<size_t>(s * kHueBins + r)];
    }
  }
  double total = 0;
  for (int s = 0; s < kSatBins; ++s) {
    for (int b = 0; b < kHueBins; ++b) {
      const float lo = t[static_cast<size_t>(std::max(0, s - 1) * kHueBins + b)];
      const float hi = t[static_cast<size_t>(std::min(kSatBins - 1, s + 1) * kHueBins + b)];
      h[static_cast<size_t>(s * kHueBins + b)] =
          0.25f * lo + 0.5f * t[static_cast<size_t>(s * kHueBins + b)] + 0.25f * hi;
      total += static_cast<double>(h[static_cast<size_t>(s * kHueBins + b)]);
    }
  }
  if (total > 0) {
    for (float& v : h) v = static_cast<float>(static_cast<double>(v) / total);
  }
}

MaskDescriptor ToDescriptor(Accumulator& a) {
  MaskDescriptor d;
  d.pixels = a.pixels;
  if (a.coloured > 0) Finalise(a.hist);
  d.hist = std::move(a.hist);
  if (a.pixels == 0) return d;
  if (a.depth_pixels > 0) {
    // pixels without depth count at the mean pixel area
    const double mean_px_area = a.area_m2 / a.depth_pixels;
    d.area_m2 = mean_px_area * a.pixels;
    const double n = a.pixels;
    const double mu = a.su / n, mv = a.sv / n;
    const double cuu = a.suu / n - mu * mu, cvv = a.svv / n - mv * mv, cuv = a.suv / n - mu * mv;
    const double tr = cuu + cvv, det = cuu * cvv - cuv * cuv;
    const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
    const double l1 = tr / 2 + disc, l2 = std::max(0.0, tr / 2 - disc);
    const double px = std::sqrt(mean_px_area);
    d.length_m = 4.0 * std::sqrt(l1 + 1.0 / 12) * px;
    d.width_m = 4.0 * std::sqrt(l2 + 1.0 / 12) * px;
  }
  return d;
}

// fills one accumulator per label from the images
std::vector<Accumulator> Accumulate(const cv::Mat& rgb, const cv::Mat& depth, double fx,
                                    const cv::Mat& labels, int count) {
  CV_Assert(rgb.type() == CV_8UC3 && labels.type() == CV_32SC1 && rgb.size() == labels.size());
  CV_Assert(depth.empty() || (depth.type() == CV_32FC1 && depth.size() == labels.size()));
  std::vector<Accumulator> acc(static_cast<size_t>(count));
  const double inv_f2 = 1.0 / (fx * fx);
  for (int r = 0; r < labels.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    const unsigned char* px = rgb.ptr<unsigned char>(r);
    const float* z = depth.empty() ? nullptr : depth.ptr<float>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (l[c] <= 0 || l[c] > count) continue;
      Accumulator& a = acc[static_cast<size_t>(l[c] - 1)];
      ++a.pixels;
      a.su += c, a.sv += r, a.suu += static_cast<double>(c) * c,
          a.svv += static_cast<double>(r) * r;
      a.suv += static_cast<double>(c) * r;
      int hb, sb;
      if (HueSat(px + 3 * c, hb, sb)) {
        a.hist[static_cast<size_t>(sb * kHueBins + hb)] += 1.0f;
        ++a.coloured;
      }
      if (z && std::isfinite(z[c]) && z[c] > 0.0f) {
        a.area_m2 += static_cast<double>(z[c]) * static_cast<double>(z[c]) * inv_f2;
        ++a.depth_pixels;
      }
    }
  }
  return acc;
}

double Bhattacharyya(const std::vector<float>& p, const std::vector<float>& q) {
  double bc = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p[i] > 0 && q[i] > 0)
      bc += std::sqrt(static_cast<double>(p[i]) * static_cast<double>(q[i]));
  }
  return std::sqrt(std::max(0.0, 1.0 - std::min(1.0, bc)));
}

}  // namespace

TargetRecognizer::TargetRecognizer(const std::vector<TargetView>& views, RecognitionParams params)
    : params_(params) {
  for (const TargetView& v : views) {
    cv::Mat labels;
    cv::Mat(v.mask > 0).convertTo(labels, CV_32SC1, 1.0 / 255.0);
    std::vector<Accumulator> acc = Accumulate(v.rgb, v.depth, v.fx, labels, 1);
    views_.push_back(ToDescriptor(acc[0]));
    max_area_ = std::max(max_area_, views_.back().area_m2);
    max_length_ = std::max(max_length_, views_.back().length_m);
    max_width_ = std::max(max_width_, views_.back().width_m);
  }
}

std::vector<MaskDescriptor> TargetRecognizer::Describe(const cv::Mat& rgb, const cv::Mat& depth,
                                                       double fx, const cv::Mat& labels,
                                                       int count) const {
  std::vector<Accumulator> acc = Accumulate(rgb, depth, fx, labels, count);
  std::vector<MaskDescriptor> out;
  out.reserve(acc.size());
  for (Accumulator& a : acc) out.push_back(ToDescriptor(a));
  return out;
}

double TargetRecognizer::Confidence(const MaskDescriptor& d) const {
  if (d.pixels < params_.min_pixels || views_.empty()) return 0.0;
  // bigger or longer than the object can ever look: not the target in any view
  double bound = 1.0;
  auto within = [&](double extent, double most) {
    const double over = extent / (params_.size_slack * most) - 1.0;
    if (extent > 0 && most > 0 && over > 0) bound *= std::exp(-(over / 0.15) * (over / 0.15));
  };
  // longer, or wider (its shorter extent), than the target looks in any of its views
  within(d.length_m, max_length_);
  if (params_.width_bound) within(d.width_m, max_width_);
  double best = 0.0;
  for (const MaskDescriptor& v : views_) {
    const double dist = Bhattacharyya(d.hist, v.hist);
    double c = std::exp(-(dist / params_.colour_scale) * (dist / params_.colour_scale));
    if (d.area_m2 > 0 && v.area_m2 > 0) {
      // a mask may be a part of the view (occlusion) but not much more than all of it
      const double rho = d.area_m2 / std::max(v.area_m2, 0.8 * max_area_);
      if (rho > params_.size_slack)
        c *= std::exp(-((rho - params_.size_slack) / 0.3) * ((rho - params_.size_slack) / 0.3));
    }
    best = std::max(best, c);
  }
  return std::clamp(best * bound, 0.0, 1.0);
}

bool TakesBestAsTarget(double best, double second, const RecognitionParams& params) {
  // above t_r, or well above every other mask
  return best > params.threshold || (best > params.margin_floor && best - second >= params.margin);
}

Recognition RecognizeTarget(const TargetRecognizer& recognizer, const cv::Mat& rgb,
                            const cv::Mat& depth, const Camera& camera, const cv::Mat& labels,
                            int count) {
  Recognition out;
  std::vector<MaskDescriptor> d = recognizer.Describe(rgb, depth, camera.fx, labels, count);
  for (int k = 0; k < count; ++k) {
    const double c = recognizer.Confidence(d[static_cast<size_t>(k)]);
    out.confidences.push_back(c);
    if (c > out.best) {
      out.second = out.best, out.best = c, out.target = k + 1;
    } else if (c > out.second) {
      out.second = c;
    }
  }
  if (!TakesBestAsTarget(out.best, out.second, recognizer.params())) out.target = 0;
  return out;
}

Perception Perceive(const cv::Mat& depth_m, const cv::Mat& rgb, const Camera& camera,
                    const BinSpec& bin, const TargetRecognizer& recognizer,
                    const SegmentationParams& params) {
  using Clock = std::chrono::steady_clock;
  Perception out;
  const auto t0 = Clock::now();
  out.segmentation = SegmentRgbd(depth_m, rgb, camera, bin, params);
  const auto t1 = Clock::now();
  out.recognition = RecognizeTarget(recognizer, rgb, depth_m, camera, out.segmentation.labels,
                                    out.segmentation.count);
  const auto t2 = Clock::now();
  out.segment_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  out.recognize_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  return out;
}

}  // namespace mechsearch
