// COCO run-length encoding of masks, and pycocotools' compressed counts strings.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "mechsearch/dataset/dataset.h"

namespace mechsearch {

Rle EncodeRle(const cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8UC1);
  Rle rle;
  rle.height = mask.rows;
  rle.width = mask.cols;
  if (mask.empty()) return rle;
  // column-major order: scan the transpose row by row
  cv::Mat t;
  cv::transpose(mask, t);
  bool prev = false;
  uint32_t run = 0;
  for (int r = 0; r < t.rows; ++r) {
    const unsigned char* row = t.ptr<unsigned char>(r);
    for (int c = 0; c < t.cols; ++c) {
      const bool on = row[c] != 0;
      if (on != prev) {
        rle.counts.push_back(run);
        run = 0;
        prev = on;
      }
      ++run;
    }
  }
  rle.counts.push_back(run);
  return rle;
}

cv::Mat DecodeRle(const Rle& rle) {
  uint64_t total = 0;
  for (uint32_t c : rle.counts) total += c;
  if (rle.height < 0 || rle.width < 0 ||
      total != static_cast<uint64_t>(rle.height) * static_cast<uint64_t>(rle.width)) {
    throw std::invalid_argument("RLE counts sum to " + std::to_string(total) + ", not " +
                                std::to_string(rle.height) + " x " + std::to_string(rle.width));
  }
  cv::Mat t(rle.width, rle.height, CV_8UC1);
  unsigned char* p = t.data;
  bool on = false;
  for (uint32_t c : rle.counts) {
    std::memset(p, on ? 255 : 0, c);
    p += c;
    on = !on;
  }
  cv::Mat out;
  cv::transpose(t, out);
  return out;
}

std::string RleToString(const Rle& rle) {
  std::string s;
  for (size_t i = 0; i < rle.counts.size(); ++i) {
    int64_t x = rle.counts[i];
    if (i > 2) x -= static_cast<int64_t>(rle.counts[i - 2]);
    bool more = true;
    while (more) {
      int64_t c = x & 0x1f;
      x >>= 5;  // arithmetic shift: negative deltas end at -1
      more = (c & 0x10) ? x != -1 : x != 0;
      if (more) c |= 0x20;
      s.push_back(static_cast<char>(c + 48));
    }
  }
  return s;
}

Rle RleFromString(const std::string& s, int height, int width) {
  Rle rle;
  rle.height = height;
  rle.width = width;
  size_t p = 0;
  while (p < s.size()) {
    int64_t x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= s.size()) throw std::invalid_argument("RLE string ends inside a number");
      const int c = static_cast<unsigned char>(s[p]) - 48;
      if (c < 0 || c > 63 || k > 12)
        throw std::invalid_argument("RLE string has a bad character at " + std::to_string(p));
      x |= static_cast<int64_t>(c & 0x1f) << (5 * k);
      more = (c & 0x20) != 0;
      ++p;
      ++k;
      if (!more && (c & 0x10)) x |= static_cast<int64_t>(~uint64_t{0} << (5 * k));
    }
    if (rle.counts.size() > 2) x += static_cast<int64_t>(rle.counts[rle.counts.size() - 2]);
    if (x < 0 || x > static_cast<int64_t>(UINT32_MAX))
      throw std::invalid_argument("RLE count out of range");
    rle.counts.push_back(static_cast<uint32_t>(x));
  }
  return rle;
}

int64_t RleArea(const Rle& rle) {
  int64_t area = 0;
  for (size_t i = 1; i < rle.counts.size(); i += 2) area += rle.counts[i];
  return area;
}

std::vector<int> RleBox(const Rle& rle) {
  const int64_t h = rle.height;
  if (h <= 0) return {0, 0, 0, 0};
  int64_t pos = 0, cmin = INT64_MAX, cmax = -1, rmin = INT64_MAX, rmax = -1;
  for (size_t i = 0; i < rle.counts.size(); ++i) {
    const int64_t n = rle.counts[i];
    if (i % 2 == 1 && n > 0) {
      // a run of ones from pos to pos + n - 1, down the columns
      const int64_t c0 = pos / h, r0 = pos % h, e = pos + n - 1, c1 = e / h, r1 = e % h;
      cmin = std::min(cmin, c0);
      cmax = std::max(cmax, c1);
      if (c0 == c1) {
        rmin = std::min(rmin, r0);
        rmax = std::max(rmax, r1);
      } else {
        rmin = 0;
        rmax = h - 1;
      }
    }
    pos += n;
  }
  if (cmax < 0) return {0, 0, 0, 0};
  return {static_cast<int>(cmin), static_cast<int>(rmin), static_cast<int>(cmax - cmin + 1),
          static_cast<int>(rmax - rmin + 1)};
}

}  // namespace mechsearch
