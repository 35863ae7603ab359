// Checked image loading. OpenCV's imread returns an empty Mat (or, for a
// truncated JPEG, a silently half-grey image); these functions instead throw
// InputError naming the file and the problem: missing, unreadable, truncated,
// corrupt, wrong channel count or bit depth.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>

namespace facet {

// A single-channel 16-bit depth image (PNG or 16-bit PGM). CV_16UC1.
cv::Mat loadDepthImage(const std::filesystem::path& path);
// An 8-bit colour image (PNG, JPEG, PPM), returned as CV_8UC3 BGR.
// Greyscale files are expanded to three channels.
cv::Mat loadColorImage(const std::filesystem::path& path);
// Width and height from the file header only, without decoding the pixels.
cv::Size readImageSize(const std::filesystem::path& path);

// The same on an in-memory file (`source` names it in messages).
cv::Mat decodeDepthImage(const std::vector<uint8_t>& bytes, const std::string& source);
cv::Mat decodeColorImage(const std::vector<uint8_t>& bytes, const std::string& source);

}  // namespace facet
