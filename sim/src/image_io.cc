#include "mechsearch/sim/image_io.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mechsearch/base/io.h"

namespace mechsearch {

cv::Mat DepthToMillimetres(const cv::Mat& depth_m) {
  CV_Assert(depth_m.type() == CV_32FC1);
  cv::Mat out(depth_m.size(), CV_16UC1);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* src = depth_m.ptr<float>(r);
    uint16_t* dst = out.ptr<uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const double mm = std::round(static_cast<double>(src[c]) * 1000.0);
      dst[c] = (std::isfinite(mm) && mm > 0.0 && mm <= 65535.0) ? static_cast<uint16_t>(mm) : 0;
    }
  }
  return out;
}

cv::Mat MillimetresToDepth(const cv::Mat& depth_mm) {
  CV_Assert(depth_mm.type() == CV_16UC1);
  cv::Mat out;
  depth_mm.convertTo(out, CV_32FC1, 1e-3);
  return out;
}

void WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  // a converted copy: the caller's RGB image stays as it is
  cv::Mat out;
  if (image.channels() == 3) {
    cv::cvtColor(image, out, cv::COLOR_RGB2BGR);
  } else {
    out = image;
  }
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", out, bytes))
    throw std::runtime_error(path.string() + ": PNG encoding failed");
  WriteFileAtomic(path,
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

cv::Size CheckPngHeader(const std::filesystem::path& path) {
  // the signature, then IHDR: length, type, width and height big-endian
  unsigned char head[24] = {};
  RequireRegularFile(path);  // a FIFO or a device would block or never end
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open image");
  in.read(reinterpret_cast<char*>(head), sizeof(head));
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (in.gcount() != sizeof(head) || std::memcmp(head, kSignature, 8) != 0 ||
      std::memcmp(head + 12, "IHDR", 4) != 0) {
    throw std::runtime_error(path.string() + ": not a PNG file");
  }
  auto be32 = [&](int at) {
    return (uint32_t{head[at]} << 24) | (uint32_t{head[at + 1]} << 16) |
           (uint32_t{head[at + 2]} << 8) | uint32_t{head[at + 3]};
  };
  const uint32_t width = be32(16), height = be32(20);
  if (width == 0 || height == 0 ||
      static_cast<int64_t>(width) * static_cast<int64_t>(height) > kMaxPngPixels) {
    throw std::runtime_error(path.string() + ": PNG of " + std::to_string(width) + " x " +
                             std::to_string(height) + " pixels is refused (at most " +
                             std::to_string(kMaxPngPixels) + " pixels)");
  }
  return {static_cast<int>(width), static_cast<int>(height)};
}

cv::Mat ReadPng(const std::filesystem::path& path) {
  CheckPngHeader(path);
  cv::Mat img = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (img.empty()) throw std::runtime_error(path.string() + ": cannot read image");
  if (img.channels() == 3) cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
  return img;
}

std::string NpyBytes(const cv::Mat& image) {
  CV_Assert(image.type() == CV_32FC1);
  // header padded with spaces so the data starts on a 64-byte boundary
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" +
                       std::to_string(image.rows) + ", " + std::to_string(image.cols) + "), }";
  const size_t preamble = 10;
  const size_t total = preamble + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  std::string bytes = "\x93NUMPY";
  bytes.push_back('\x01');
  bytes.push_back('\x00');
  bytes.push_back(static_cast<char>(header.size() & 0xff));
  bytes.push_back(static_cast<char>(header.size() >> 8));
  bytes += header;
  cv::Mat contiguous = image.isContinuous() ? image : image.clone();
  bytes.append(reinterpret_cast<const char*>(contiguous.data), contiguous.total() * sizeof(float));
  return bytes;
}

void WriteNpy(const std::filesystem::path& path, const cv::Mat& image) {
  WriteFileAtomic(path, NpyBytes(image));
}

cv::Mat ReadNpy(const std::filesystem::path& path) {
  std::string bytes = ReadFile(path);
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0) {
    throw std::runtime_error(path.string() + ": not a .npy file");
  }
  const size_t header_len =
      static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
  const std::string header = bytes.substr(10, header_len);
  if (header.find("'<f4'") == std::string::npos)
    throw std::runtime_error(path.string() + ": not float32");
  int rows = 0, cols = 0;
  size_t shape = header.find("'shape': (");
  if (shape == std::string::npos ||
      std::sscanf(header.c_str() + shape + 10, "%d, %d", &rows, &cols) != 2) {
    throw std::runtime_error(path.string() + ": no 2-D shape in the header");
  }
  const size_t data = 10 + header_len;
  if (rows <= 0 || cols <= 0 || bytes.size() != data + static_cast<size_t>(rows) * cols * 4) {
    throw std::runtime_error(path.string() + ": size does not match its shape");
  }
  cv::Mat out(rows, cols, CV_32FC1);
  std::memcpy(out.data, bytes.data() + data, static_cast<size_t>(rows) * cols * 4);
  return out;
}

cv::Mat ColorizeDepth(const cv::Mat& depth_m) {
  double lo = 0, hi = 0;
  cv::Mat valid = depth_m > 0;
  cv::minMaxLoc(depth_m, &lo, &hi, nullptr, nullptr, valid);
  cv::Mat scaled;
  const double span = std::max(hi - lo, 1e-6);
  depth_m.convertTo(scaled, CV_8UC1, -255.0 / span, 255.0 * hi / span);
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), ~valid);
  cv::cvtColor(colour, colour, cv::COLOR_BGR2RGB);
  return colour;
}

cv::Mat ColorizeLabels(const cv::Mat& labels) {
  cv::Mat out(labels.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int r = 0; r < labels.rows; ++r) {
    const uint16_t* src = labels.ptr<uint16_t>(r);
    cv::Vec3b* dst = out.ptr<cv::Vec3b>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (!src[c]) continue;
      // golden-ratio hues keep neighbouring ids apart
      const double h = std::fmod(src[c] * 0.618033988749895, 1.0) * 180.0;
      cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(h, 200, 230)), rgb;
      cv::cvtColor(hsv, rgb, cv::COLOR_HSV2RGB);
      dst[c] = rgb.at<cv::Vec3b>(0, 0);
    }
  }
  return out;
}

}  // namespace mechsearch
