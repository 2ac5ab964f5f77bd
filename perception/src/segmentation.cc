#include "mechsearch/perception/segmentation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <queue>
#include <unordered_map>

#include <opencv2/imgproc.hpp>

namespace mechsearch {
namespace {

// depth with every invalid return (NaN, inf, <= 0) set to 0
cv::Mat CleanDepth(const cv::Mat& depth_m) {
  CV_Assert(depth_m.type() == CV_32FC1);
  cv::Mat out(depth_m.size(), CV_32FC1);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* in = depth_m.ptr<float>(r);
    float* o = out.ptr<float>(r);
    for (int c = 0; c < depth_m.cols; ++c)
      o[c] = std::isfinite(in[c]) && in[c] > 0.0f ? in[c] : 0.0f;
  }
  return out;
}

// union-find over dense indices, path halving
struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int x) {
    while (parent[static_cast<size_t>(x)] != x) {
      parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
      x = parent[static_cast<size_t>(x)];
    }
    return x;
  }
  void Union(int a, int b) {
    a = Find(a), b = Find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    parent[static_cast<size_t>(a)] = b;  // the smaller index is the root: deterministic
  }
};

// drops instances below min_area, renumbers the rest 1..n in raster order, fills areas and scores
Segmentation Finish(cv::Mat labels, int max_label, int min_area) {
  std::vector<int> area(static_cast<size_t>(max_label) + 1, 0);
  for (int r = 0; r < labels.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    for (int c = 0; c < labels.cols; ++c) ++area[static_cast<size_t>(l[c])];
  }
  std::vector<int> remap(area.size(), -1);
  remap[0] = 0;
  Segmentation seg;
  for (int r = 0; r < labels.rows; ++r) {
    int* l = labels.ptr<int>(r);
    for (int c = 0; c < labels.cols; ++c) {
      const size_t k = static_cast<size_t>(l[c]);
      if (remap[k] < 0) {
        if (area[k] >= min_area) {
          remap[k] = ++seg.count;
          seg.areas.push_back(area[k]);
          seg.scores.push_back(InstanceScore(area[k]));
        } else {
          remap[k] = 0;
        }
      }
      l[c] = remap[k];
    }
  }
  seg.labels = std::move(labels);
  return seg;
}

// merges region B into region A when A holds at least `enclosed` of B's boundary with other
// regions, at most `max_open` of B's boundary is background, and B lies on average `deeper`
// metres behind A
void MergeCavities(cv::Mat& labels, const cv::Mat& depth, int n, double enclosed, double max_open,
                   double deeper) {
  // boundary pixel pairs between labels: count and summed depth difference
  struct Contact {
    int count = 0;
  };
  std::map<std::pair<int, int>, Contact> contacts;
  std::vector<int> boundary(static_cast<size_t>(n), 0),
      open(static_cast<size_t>(n), 0);  // all, to background
  const int rows = labels.rows, cols = labels.cols;
  for (int r = 0; r < rows; ++r) {
    const int* l = labels.ptr<int>(r);
    const int* l2 = r + 1 < rows ? labels.ptr<int>(r + 1) : nullptr;
    for (int c = 0; c < cols; ++c) {
      auto pair = [&](int a, int b) {
        if (a == b) return;
        if (a > 0) ++boundary[static_cast<size_t>(a)], open[static_cast<size_t>(a)] += b == 0;
        if (b > 0) ++boundary[static_cast<size_t>(b)], open[static_cast<size_t>(b)] += a == 0;
        if (a == 0 || b == 0) return;
        ++contacts[{a, b}].count;
        ++contacts[{b, a}].count;
      };
      if (c + 1 < cols) pair(l[c], l[c + 1]);
      if (l2) pair(l[c], l2[c]);
    }
  }
  // mean depth of each region
  std::vector<double> zsum(static_cast<size_t>(n), 0.0);
  std::vector<int> zcount(static_cast<size_t>(n), 0);
  for (int r = 0; r < rows; ++r) {
    const int* l = labels.ptr<int>(r);
    const float* z = depth.ptr<float>(r);
    for (int c = 0; c < cols; ++c) {
      if (l[c] > 0 && z[c] > 0.0f)
        zsum[static_cast<size_t>(l[c])] += static_cast<double>(z[c]),
            ++zcount[static_cast<size_t>(l[c])];
    }
  }
  auto mean_z = [&](int k) {
    return zcount[static_cast<size_t>(k)]
               ? zsum[static_cast<size_t>(k)] / zcount[static_cast<size_t>(k)]
               : 0.0;
  };
  DisjointSets sets(static_cast<size_t>(n));
  for (const auto& [key, ct] : contacts) {
    const int b = key.first, a = key.second;
    const double all = boundary[static_cast<size_t>(b)],
                 labelled = all - open[static_cast<size_t>(b)];
    if (ct.count >= enclosed * labelled && open[static_cast<size_t>(b)] <= max_open * all &&
        mean_z(b) > mean_z(a) + deeper) {
      sets.Union(a, b);
    }
  }
  for (int r = 0; r < rows; ++r) {
    int* l = labels.ptr<int>(r);
    for (int c = 0; c < cols; ++c) {
      if (l[c] > 0) l[c] = sets.Find(l[c]);
    }
  }
}

// each pixel's chromaticity (r, g over r + g + b) and whether it is bright enough to trust
struct Chromaticity {
  cv::Mat rg;       // CV_32FC2
  cv::Mat trusted;  // CV_8UC1, 255 where the mean channel value is at least `dark`
};
Chromaticity ChromaticityOf(const cv::Mat& rgb, double dark) {
  CV_Assert(rgb.type() == CV_8UC3);
  Chromaticity out{cv::Mat(rgb.size(), CV_32FC2), cv::Mat(rgb.size(), CV_8UC1)};
  const float min_sum = static_cast<float>(3.0 * dark);
  for (int r = 0; r < rgb.rows; ++r) {
    const cv::Vec3b* p = rgb.ptr<cv::Vec3b>(r);
    cv::Vec2f* q = out.rg.ptr<cv::Vec2f>(r);
    unsigned char* t = out.trusted.ptr<unsigned char>(r);
    for (int c = 0; c < rgb.cols; ++c) {
      const float sum = static_cast<float>(p[c][0]) + p[c][1] + p[c][2];
      t[c] = sum >= min_sum && sum > 0.0f ? 255 : 0;
      q[c] = sum > 0.0f ? cv::Vec2f(p[c][0] / sum, p[c][1] / sum) : cv::Vec2f(0.0f, 0.0f);
    }
  }
  return out;
}

// merges neighbouring regions (labels 1..n-1) whose mean chromaticities lie closer than
// params.merge, when they share at least params.min_shared boundary pixel pairs; where most of
// that boundary is a depth jump (one lies on the other) the colours must agree within
// params.merge_across_jump
void MergeSameColour(cv::Mat& labels, const Chromaticity& chroma, const cv::Mat& depth, int n,
                     const ColourCueParams& params, float jump) {
  const int rows = labels.rows, cols = labels.cols;
  std::vector<cv::Vec2d> sum(static_cast<size_t>(n), cv::Vec2d(0, 0));
  std::vector<int> count(static_cast<size_t>(n), 0);
  struct Boundary {
    int pixels = 0, jumps = 0;
  };
  std::map<std::pair<int, int>, Boundary> shared;
  auto touch = [&](int a, int b, float za, float zb) {
    Boundary& s = shared[{std::min(a, b), std::max(a, b)}];
    ++s.pixels;
    s.jumps += std::abs(za - zb) > jump;
  };
  for (int r = 0; r < rows; ++r) {
    const int* l = labels.ptr<int>(r);
    const int* l2 = r + 1 < rows ? labels.ptr<int>(r + 1) : nullptr;
    const float* z = depth.ptr<float>(r);
    const float* z2 = r + 1 < rows ? depth.ptr<float>(r + 1) : nullptr;
    const cv::Vec2f* q = chroma.rg.ptr<cv::Vec2f>(r);
    const unsigned char* t = chroma.trusted.ptr<unsigned char>(r);
    for (int c = 0; c < cols; ++c) {
      const int k = l[c];
      if (k <= 0) continue;
      if (t[c])
        sum[static_cast<size_t>(k)] += cv::Vec2d(q[c][0], q[c][1]), ++count[static_cast<size_t>(k)];
      if (c + 1 < cols && l[c + 1] > 0 && l[c + 1] != k) touch(k, l[c + 1], z[c], z[c + 1]);
      if (l2 && l2[c] > 0 && l2[c] != k) touch(k, l2[c], z[c], z2[c]);
    }
  }
  DisjointSets sets(static_cast<size_t>(n));
  for (const auto& [pair, boundary] : shared) {
    const size_t a = static_cast<size_t>(pair.first), b = static_cast<size_t>(pair.second);
    if (boundary.pixels < params.min_shared || !count[a] || !count[b]) continue;
    const double tolerance =
        2 * boundary.jumps > boundary.pixels ? params.merge_across_jump : params.merge;
    if (cv::norm(sum[a] / count[a] - sum[b] / count[b]) < tolerance) {
      sets.Union(pair.first, pair.second);
    }
  }
  for (int r = 0; r < rows; ++r) {
    int* l = labels.ptr<int>(r);
    for (int c = 0; c < cols; ++c) {
      if (l[c] > 0) l[c] = sets.Find(l[c]);
    }
  }
}

}  // namespace

double InstanceScore(int area) { return 1.0 - std::exp(-static_cast<double>(area) / 1500.0); }

cv::Mat ForegroundMask(const cv::Mat& depth_m, const Camera& camera, const BinSpec& bin,
                       const ForegroundParams& params, cv::Mat* points) {
  CV_Assert(depth_m.type() == CV_32FC1);
  cv::Mat mask(depth_m.size(), CV_8UC1, cv::Scalar(0));
  if (points) points->create(depth_m.size(), CV_32FC3);
  // a pixel's world point is t + z (d0 + u du + v dv): the ray is linear in (u, v)
  const Eigen::Matrix3d R = camera.world_from_camera.linear();
  const Eigen::Vector3d t = camera.world_from_camera.translation();
  const Eigen::Vector3d d0 =
      R * Eigen::Vector3d(-camera.cx / camera.fx, -camera.cy / camera.fy, 1.0);
  const Eigen::Vector3d du = R.col(0) / camera.fx, dv = R.col(1) / camera.fy;
  const double hx = bin.InnerHalfX() - params.wall_margin,
               hy = bin.InnerHalfY() - params.wall_margin;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* z = depth_m.ptr<float>(r);
    unsigned char* m = mask.ptr<unsigned char>(r);
    cv::Vec3f* p = points ? points->ptr<cv::Vec3f>(r) : nullptr;
    const Eigen::Vector3d row_dir = d0 + r * dv;
    for (int c = 0; c < depth_m.cols; ++c) {
      const double zc = z[c];
      if (!(zc > 0.0) || !std::isfinite(zc)) {
        if (p) p[c] = cv::Vec3f(nan, nan, nan);
        continue;
      }
      const Eigen::Vector3d w = t + zc * (row_dir + c * du);
      if (p)
        p[c] = cv::Vec3f(static_cast<float>(w.x()), static_cast<float>(w.y()),
                         static_cast<float>(w.z()));
      m[c] = std::abs(w.x()) < hx && std::abs(w.y()) < hy && w.z() > params.floor_margin &&
                     w.z() < params.max_height
                 ? 255
                 : 0;
    }
  }
  return mask;
}

namespace {

// edges: depth jumps to a neighbour and concave creases (second differences) in 4
// directions, and with colour, colour changes (creases then only where colour cannot tell)
cv::Mat Edges(const cv::Mat& depth, const cv::Mat& fg, const std::optional<Chromaticity>& chroma,
              const SegmentationParams& params) {
  const int rows = depth.rows, cols = depth.cols;
  const double colour_edge = params.colour.edge;
  const bool creases_everywhere = !chroma || params.colour.keep_creases;
  cv::Mat edge(depth.size(), CV_8UC1, cv::Scalar(0));
  const int dirs[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  const int s = std::max(1, params.crease_step);
  const float jump = static_cast<float>(params.jump),
              jump_rel = static_cast<float>(params.jump_rel);
  const float crease = static_cast<float>(params.crease);
  const float slope_ratio = static_cast<float>(params.slope_ratio);
  for (int r = 0; r < rows; ++r) {
    const float* z = depth.ptr<float>(r);
    const unsigned char* f = fg.ptr<unsigned char>(r);
    unsigned char* e = edge.ptr<unsigned char>(r);
    for (int c = 0; c < cols; ++c) {
      if (!f[c]) continue;
      const float zp = z[c];
      for (const auto& d : dirs) {
        // jump to the next pixel, well above the slope on either side (a steep face is
        // not a discontinuity): both sides become edge
        const int r1 = r + d[1], c1 = c + d[0];
        if (r1 >= 0 && r1 < rows && c1 >= 0 && c1 < cols) {
          const float zq = depth.at<float>(r1, c1);
          const float step = std::abs(zq - zp);
          if (zq > 0.0f && step > jump + jump_rel * zp) {
            float slope = 0.0f;
            const int r0 = r - d[1], c0 = c - d[0], r2 = r1 + d[1], c2 = c1 + d[0];
            if (r0 >= 0 && r0 < rows && c0 >= 0 && c0 < cols && depth.at<float>(r0, c0) > 0.0f) {
              slope = std::max(slope, std::abs(zp - depth.at<float>(r0, c0)));
            }
            if (r2 >= 0 && r2 < rows && c2 >= 0 && c2 < cols && depth.at<float>(r2, c2) > 0.0f) {
              slope = std::max(slope, std::abs(depth.at<float>(r2, c2) - zq));
            }
            if (step > slope_ratio * slope) {
              e[c] = 255;
              edge.at<unsigned char>(r1, c1) = 255;
            }
          }
        }
        // a colour change to the next pixel (both trusted): both sides become edge
        if (chroma && r1 >= 0 && r1 < rows && c1 >= 0 && c1 < cols &&
            chroma->trusted.at<unsigned char>(r, c) && chroma->trusted.at<unsigned char>(r1, c1) &&
            cv::norm(chroma->rg.at<cv::Vec2f>(r, c) - chroma->rg.at<cv::Vec2f>(r1, c1)) >
                colour_edge) {
          e[c] = 255;
          edge.at<unsigned char>(r1, c1) = 255;
        }
        // concave crease: the pixel lies farther than the mean of its two neighbours at +-s
        // (with colour, only where the colour cannot tell: an object's own creases stay whole)
        if (!creases_everywhere && chroma->trusted.at<unsigned char>(r, c)) continue;
        const int ra = r - s * d[1], ca = c - s * d[0], rb = r + s * d[1], cb = c + s * d[0];
        if (ra < 0 || ra >= rows || rb < 0 || rb >= rows || ca < 0 || ca >= cols || cb < 0 ||
            cb >= cols)
          continue;
        const float za = depth.at<float>(ra, ca), zb = depth.at<float>(rb, cb);
        if (za > 0.0f && zb > 0.0f && 2.0f * zp - za - zb > crease) e[c] = 255;
      }
    }
  }

  return edge;
}

// seeds: edge-free foreground regions big enough to stand for an object, labelled 1..n-1
// (0 elsewhere, and for regions too small); returns n
int Seeds(const cv::Mat& fg, const cv::Mat& edge, const SegmentationParams& params,
          cv::Mat& labels) {
  const int rows = fg.rows, cols = fg.cols;
  cv::Mat interior = fg & ~edge;
  cv::Mat stats, centroids;
  const int n = cv::connectedComponentsWithStats(interior, labels, stats, centroids, 4, CV_32S);
  std::vector<int> keep(static_cast<size_t>(n), 0);
  for (int k = 1; k < n; ++k)
    keep[static_cast<size_t>(k)] = stats.at<int>(k, cv::CC_STAT_AREA) >= params.min_seed ? k : 0;
  for (int r = 0; r < rows; ++r) {
    int* l = labels.ptr<int>(r);
    for (int c = 0; c < cols; ++c) l[c] = keep[static_cast<size_t>(l[c])];
  }
  return n;
}

// the 4-neighbourhood
constexpr int kNeighbours[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};

// seeded region growing into the rest of the foreground, closest depth first
void GrowRegions(const cv::Mat& depth, const cv::Mat& fg, cv::Mat& labels) {
  const int rows = depth.rows, cols = depth.cols;
  struct Item {
    float cost;
    uint32_t order;
    int index;
    int label;
    bool operator<(const Item& o) const { return cost != o.cost ? cost > o.cost : order > o.order; }
  };
  std::priority_queue<Item> queue;
  uint32_t order = 0;
  const float* zd = depth.ptr<float>(0);
  int* lab = labels.ptr<int>(0);
  const unsigned char* fgd = fg.ptr<unsigned char>(0);
  auto push_neighbours = [&](int idx) {
    const int r = idx / cols, c = idx % cols;
    for (const auto& d : kNeighbours) {
      const int r1 = r + d[1], c1 = c + d[0];
      if (r1 < 0 || r1 >= rows || c1 < 0 || c1 >= cols) continue;
      const int j = r1 * cols + c1;
      if (lab[j] != 0 || !fgd[j]) continue;
      queue.push({std::abs(zd[j] - zd[idx]), order++, j, lab[idx]});
    }
  };
  for (int i = 0; i < rows * cols; ++i) {
    if (lab[i] != 0) push_neighbours(i);
  }
  while (!queue.empty()) {
    const Item it = queue.top();
    queue.pop();
    if (lab[it.index] != 0) continue;
    lab[it.index] = it.label;
    push_neighbours(it.index);
  }
}

// holes (no return) next to an instance join it, up to `depth_px` pixels deep
void FillHoles(const cv::Mat& depth, int depth_px, cv::Mat& labels) {
  const int rows = depth.rows, cols = depth.cols;
  const float* zd = depth.ptr<float>(0);
  int* lab = labels.ptr<int>(0);
  std::vector<int> frontier, next;
  for (int i = 0; i < rows * cols; ++i) {
    if (lab[i] != 0) frontier.push_back(i);
  }
  for (int step = 0; step < depth_px && !frontier.empty(); ++step) {
    next.clear();
    for (int idx : frontier) {
      const int r = idx / cols, c = idx % cols;
      for (const auto& d : kNeighbours) {
        const int r1 = r + d[1], c1 = c + d[0];
        if (r1 < 0 || r1 >= rows || c1 < 0 || c1 >= cols) continue;
        const int j = r1 * cols + c1;
        if (lab[j] != 0 || zd[j] > 0.0f) continue;
        lab[j] = lab[idx];
        next.push_back(j);
      }
    }
    std::swap(frontier, next);
  }
}

// the edge-and-grow segmenter; rgb (may be null) adds the colour cues
Segmentation Segment(const cv::Mat& depth_m, const cv::Mat* rgb, const Camera& camera,
                     const BinSpec& bin, const SegmentationParams& params) {
  cv::Mat depth = CleanDepth(depth_m);
  if (params.smooth >= 3) {
    cv::Mat smoothed;
    cv::medianBlur(depth, smoothed, params.smooth >= 5 ? 5 : 3);
    // the median must not invent returns in holes
    smoothed.setTo(0.0f, depth == 0.0f);
    depth = smoothed;
  }
  const cv::Mat fg = ForegroundMask(depth, camera, bin, params.foreground);
  // colour, where given: chromaticity and where it can be trusted
  std::optional<Chromaticity> chroma;
  if (rgb) {
    CV_Assert(rgb->size() == depth.size());
    chroma = ChromaticityOf(*rgb, params.colour.dark);
  }
  const cv::Mat edge = Edges(depth, fg, chroma, params);
  cv::Mat labels;
  const int n = Seeds(fg, edge, params, labels);
  GrowRegions(depth, fg, labels);
  // a region seen through the opening of another (a cup's inside, a bowl's bottom) is that
  // object: merge regions almost enclosed by one neighbour and lying deeper than it
  if (params.merge_cavities)
    MergeCavities(labels, depth, n, params.cavity_enclosed, params.cavity_open,
                  params.cavity_depth);
  // with colour: neighbouring regions of one colour are one object (split by its own shape)
  if (chroma)
    MergeSameColour(labels, *chroma, depth, n, params.colour, static_cast<float>(params.jump));
  FillHoles(depth, params.hole_fill, labels);
  return Finish(labels, n, params.min_area);
}

}  // namespace

Segmentation SegmentDepth(const cv::Mat& depth_m, const Camera& camera, const BinSpec& bin,
                          const SegmentationParams& params) {
  return Segment(depth_m, nullptr, camera, bin, params);
}

Segmentation SegmentRgbd(const cv::Mat& depth_m, const cv::Mat& rgb, const Camera& camera,
                         const BinSpec& bin, const SegmentationParams& params) {
  return Segment(depth_m, params.colour.use ? &rgb : nullptr, camera, bin, params);
}

Segmentation ClusterEuclidean(const cv::Mat& depth_m, const Camera& camera, const BinSpec& bin,
                              const ClusteringParams& params) {
  cv::Mat depth = CleanDepth(depth_m);
  cv::Mat points;
  const cv::Mat fg = ForegroundMask(depth, camera, bin, params.foreground, &points);
  const int rows = depth.rows, cols = depth.cols;
  // foreground points sorted into a voxel grid of cell = tolerance
  struct Entry {
    uint64_t key;
    int pixel;
  };
  const double cell = params.tolerance;
  auto key_of = [&](int64_t x, int64_t y, int64_t z) {
    return (static_cast<uint64_t>(x + (1 << 20)) << 42) |
           (static_cast<uint64_t>(y + (1 << 20)) << 21) | static_cast<uint64_t>(z + (1 << 20));
  };
  std::vector<Entry> entries;
  std::vector<cv::Vec3f> pt;
  for (int r = 0; r < rows; ++r) {
    const unsigned char* f = fg.ptr<unsigned char>(r);
    const cv::Vec3f* p = points.ptr<cv::Vec3f>(r);
    for (int c = 0; c < cols; ++c) {
      if (!f[c]) continue;
      const auto ix = static_cast<int64_t>(std::floor(static_cast<double>(p[c][0]) / cell));
      const auto iy = static_cast<int64_t>(std::floor(static_cast<double>(p[c][1]) / cell));
      const auto iz = static_cast<int64_t>(std::floor(static_cast<double>(p[c][2]) / cell));
      entries.push_back({key_of(ix, iy, iz), r * cols + c});
    }
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.key != b.key ? a.key < b.key : a.pixel < b.pixel;
  });
  std::unordered_map<uint64_t, std::pair<int, int>> cells;  // key -> [begin, end) in entries
  for (size_t i = 0; i < entries.size();) {
    size_t j = i;
    while (j < entries.size() && entries[j].key == entries[i].key) ++j;
    cells.emplace(entries[i].key, std::make_pair(static_cast<int>(i), static_cast<int>(j)));
    i = j;
  }
  // points closer than the tolerance are joined (each pair of cells visited once)
  DisjointSets sets(entries.size());
  const float tol2 = static_cast<float>(cell * cell);
  const float* pts = points.ptr<float>(0);
  for (const auto& [key, range] : cells) {
    const int64_t ix = static_cast<int64_t>(key >> 42) - (1 << 20);
    const int64_t iy = static_cast<int64_t>((key >> 21) & ((1u << 21) - 1)) - (1 << 20);
    const int64_t iz = static_cast<int64_t>(key & ((1u << 21) - 1)) - (1 << 20);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const uint64_t other = key_of(ix + dx, iy + dy, iz + dz);
          if (other < key) continue;
          auto it = cells.find(other);
          if (it == cells.end()) continue;
          for (int a = range.first; a < range.second; ++a) {
            const float* pa = pts + 3 * entries[static_cast<size_t>(a)].pixel;
            for (int b = other == key ? a + 1 : it->second.first; b < it->second.second; ++b) {
              if (sets.Find(a) == sets.Find(b)) continue;
              const float* pb = pts + 3 * entries[static_cast<size_t>(b)].pixel;
              const float ex = pa[0] - pb[0], ey = pa[1] - pb[1], ez = pa[2] - pb[2];
              if (ex * ex + ey * ey + ez * ez < tol2) sets.Union(a, b);
            }
          }
        }
      }
    }
  }
  // clusters to a label image (label = root index + 1, renumbered by Finish)
  cv::Mat labels(depth.size(), CV_32SC1, cv::Scalar(0));
  int* lab = labels.ptr<int>(0);
  std::vector<int> root_label(entries.size(), 0);
  int next = 0;
  for (size_t i = 0; i < entries.size(); ++i) {
    const size_t root = static_cast<size_t>(sets.Find(static_cast<int>(i)));
    if (root_label[root] == 0) root_label[root] = ++next;
    lab[entries[i].pixel] = root_label[root];
  }
  return Finish(labels, next, params.min_area);
}

}  // namespace mechsearch
