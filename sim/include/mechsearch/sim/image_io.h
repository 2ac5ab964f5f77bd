// Image files: depth in millimetres and float32, masks, all written atomically.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace mechsearch {

// metres (CV_32F, 0 = no return) to 16-bit millimetres (CV_16U, 0 = no return), rounded;
// depths beyond 65.535 m, NaN and negatives become 0.
cv::Mat DepthToMillimetres(const cv::Mat& depth_m);
// 16-bit millimetres back to float metres
cv::Mat MillimetresToDepth(const cv::Mat& depth_mm);

// PNG (8/16-bit, 1 or 3 channels; 3-channel input is RGB order) written atomically
void WritePng(const std::filesystem::path& path, const cv::Mat& image);
// the most pixels a PNG we read back may have (16384 x 16384): a larger one is refused
// from its header, before a decoder allocates for it
inline constexpr int64_t kMaxPngPixels = int64_t{1} << 28;
// width and height from a PNG's header (IHDR). Throws std::runtime_error naming the file when
// it is not a PNG or its size is zero or over kMaxPngPixels.
cv::Size CheckPngHeader(const std::filesystem::path& path);
// reads a PNG as stored (16-bit stays 16-bit; colour comes back RGB), its header checked first
cv::Mat ReadPng(const std::filesystem::path& path);
// a float32 single-channel image as a NumPy .npy file (little-endian '<f4', C order)
void WriteNpy(const std::filesystem::path& path, const cv::Mat& image);
// the bytes of that .npy file (header padded to 64 bytes, then the pixels)
std::string NpyBytes(const cv::Mat& image);
cv::Mat ReadNpy(const std::filesystem::path& path);

// a false-colour view of depth for people (near = warm), CV_8UC3 RGB
cv::Mat ColorizeDepth(const cv::Mat& depth_m);
// a distinct colour per instance id (0 stays black), CV_8UC3 RGB
cv::Mat ColorizeLabels(const cv::Mat& labels);

}  // namespace mechsearch
