#include "mechsearch/policies/quality_calibration.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>

namespace mechsearch {

void QualityCalibration::Validate() const {
  if (quality.size() != success.size())
    throw ConfigError("success", "must have as many knots as 'quality' (" +
                                     std::to_string(quality.size()) + "), got " +
                                     std::to_string(success.size()));
  for (size_t k = 0; k < quality.size(); ++k) {
    if (!std::isfinite(quality[k]) || (k > 0 && quality[k] <= quality[k - 1]))
      throw ConfigError("quality",
                        "must be finite and strictly increasing, not at knot " + std::to_string(k));
    if (!(success[k] >= 0.0 && success[k] <= 1.0) || (k > 0 && success[k] < success[k - 1]))
      throw ConfigError("success",
                        "must lie in [0, 1] and never decrease, not at knot " + std::to_string(k));
  }
}

double QualityCalibration::operator()(double q) const {
  // no knots, or a quality that is not a number: passed through
  if (quality.empty() || std::isnan(q)) return q;
  if (q <= quality.front()) return success.front();
  if (q >= quality.back()) return success.back();
  // the segment that holds q, interpolated
  const auto hi = std::upper_bound(quality.begin(), quality.end(), q);
  const size_t k = static_cast<size_t>(hi - quality.begin());
  const double t = (q - quality[k - 1]) / (quality[k] - quality[k - 1]);
  return success[k - 1] + t * (success[k] - success[k - 1]);
}

template <class V>
void Fields(V& v, QualityCalibration& c) {
  v("quality", c.quality);
  v("success", c.success);
}

void to_json(nlohmann::json& j, const QualityCalibration& value) {
  json_fields::Writer w(j);
  Fields(w, const_cast<QualityCalibration&>(value));
}

void from_json(const nlohmann::json& j, QualityCalibration& value) {
  // the two lists are one value: both are given, or neither
  if (j.is_object() && j.contains("quality") != j.contains("success"))
    throw ConfigError(j.contains("quality") ? "success" : "quality",
                      "a calibration gives both 'quality' and 'success' (empty lists: none)");
  QualityCalibration c = value;
  json_fields::Reader r(j);
  Fields(r, c);
  r.Finish();
  // the knots must make a monotone map
  c.Validate();
  value = std::move(c);
}

// the fitted knots, rounded to 4 and 3 decimals (the fit's output is
// docs/physical_mode/calibration/calibration.json)
QualityCalibration PhysicalSuctionCalibration() {
  return {{0.0,    0.013,  0.04,   0.071,  0.0934, 0.1078, 0.138,  0.1638, 0.1808, 0.2183,
           0.2574, 0.2828, 0.2976, 0.3115, 0.3423, 0.3758, 0.391,  0.43,   0.4818, 0.5118,
           0.5355, 0.5495, 0.5773, 0.6312, 0.6738, 0.7053, 0.7727, 0.8768, 0.9517},
          {0.007, 0.029, 0.095, 0.111, 0.114, 0.167, 0.173, 0.22,  0.316, 0.329,
           0.385, 0.419, 0.459, 0.462, 0.475, 0.531, 0.55,  0.596, 0.596, 0.639,
           0.7,   0.722, 0.809, 0.829, 0.863, 0.871, 0.9,   0.984, 1.0}};
}

QualityCalibration PhysicalJawCalibration() {
  return {{0.0234, 0.0685, 0.1399, 0.2382, 0.4734, 0.7541},
          {0.608, 0.683, 0.727, 0.733, 0.787, 0.891}};
}

namespace {

struct Block {
  double quality_sum = 0.0;
  double successes = 0.0;
  int n = 0;
  double Rate() const { return successes / n; }
  void Absorb(const Block& b) {
    quality_sum += b.quality_sum;
    successes += b.successes;
    n += b.n;
  }
};

}  // namespace

QualityCalibration FitQualityCalibration(std::vector<GraspOutcome> outcomes, int min_block) {
  if (outcomes.empty()) throw std::invalid_argument("no grasp outcomes to fit a calibration to");
  if (min_block < 1) throw std::invalid_argument("min_block must be at least 1");
  for (const GraspOutcome& o : outcomes) {
    if (!std::isfinite(o.quality)) throw std::invalid_argument("a grasp quality is not finite");
  }
  std::sort(outcomes.begin(), outcomes.end(),
            [](const GraspOutcome& a, const GraspOutcome& b) { return a.quality < b.quality; });
  // equal qualities share a block from the start
  std::vector<Block> ties;
  for (size_t i = 0; i < outcomes.size(); ++i) {
    const Block b{outcomes[i].quality, outcomes[i].success ? 1.0 : 0.0, 1};
    if (i > 0 && outcomes[i].quality == outcomes[i - 1].quality) {
      ties.back().Absorb(b);
    } else {
      ties.push_back(b);
    }
  }
  // pool adjacent violators: a block whose rate is not above the one before joins it
  std::vector<Block> blocks;
  for (const Block& b : ties) {
    blocks.push_back(b);
    while (blocks.size() >= 2 && blocks[blocks.size() - 2].Rate() >= blocks.back().Rate()) {
      blocks[blocks.size() - 2].Absorb(blocks.back());
      blocks.pop_back();
    }
  }
  // small blocks join the neighbour whose rate is closer (merging neighbours keeps order)
  while (blocks.size() >= 2) {
    size_t small = 0;
    for (size_t k = 1; k < blocks.size(); ++k) {
      if (blocks[k].n < blocks[small].n) small = k;
    }
    if (blocks[small].n >= min_block) break;
    size_t into = small == 0 ? 1 : small - 1;
    if (small > 0 && small + 1 < blocks.size() &&
        std::abs(blocks[small + 1].Rate() - blocks[small].Rate()) <
            std::abs(blocks[small - 1].Rate() - blocks[small].Rate()))
      into = small + 1;
    blocks[std::min(small, into)].Absorb(blocks[std::max(small, into)]);
    blocks.erase(blocks.begin() + static_cast<std::ptrdiff_t>(std::max(small, into)));
  }
  // a knot per block, at its mean quality
  QualityCalibration c;
  for (const Block& b : blocks) {
    c.quality.push_back(b.quality_sum / b.n);
    c.success.push_back(b.Rate());
  }
  return c;
}

}  // namespace mechsearch
