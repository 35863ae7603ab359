#include "core/image_io.h"

#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace facet {

namespace {

constexpr uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

std::vector<uint8_t> readBytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path, "file does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open for reading");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path, "read error");
  return bytes;
}

bool isPng(const std::vector<uint8_t>& b) {
  return b.size() >= 8 && std::memcmp(b.data(), kPngSignature, 8) == 0;
}
bool isJpeg(const std::vector<uint8_t>& b) { return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF; }
bool isPnm(const std::vector<uint8_t>& b) { return b.size() >= 2 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6'; }

// Walks the PNG chunk list; truncation or a missing IEND means a cut file.
void checkPngComplete(const std::vector<uint8_t>& b, const std::string& source) {
  size_t pos = 8;
  while (true) {
    if (pos + 12 > b.size()) throw InputError(source, "PNG is truncated (no IEND chunk)");
    const uint32_t len = (uint32_t(b[pos]) << 24) | (uint32_t(b[pos + 1]) << 16) |
                         (uint32_t(b[pos + 2]) << 8) | uint32_t(b[pos + 3]);
    if (len > b.size() || pos + 12 + size_t(len) > b.size())
      throw InputError(source, "PNG is truncated (a chunk runs past the end of the file)");
    if (std::memcmp(&b[pos + 4], "IEND", 4) == 0) return;
    pos += 12 + size_t(len);
  }
}

// A JPEG ends with the EOI marker; libjpeg otherwise pads the missing rows grey.
void checkJpegComplete(const std::vector<uint8_t>& b, const std::string& source) {
  size_t end = b.size();
  while (end > 2 && (b[end - 1] == 0 || b[end - 1] == '\n' || b[end - 1] == '\r')) --end;
  if (end < 4 || b[end - 2] != 0xFF || b[end - 1] != 0xD9)
    throw InputError(source, "JPEG is truncated (no end-of-image marker)");
}

cv::Mat decode(const std::vector<uint8_t>& bytes, const std::string& source, int flags) {
  if (bytes.empty()) throw InputError(source, "file is empty");
  if (isPng(bytes)) checkPngComplete(bytes, source);
  else if (isJpeg(bytes)) checkJpegComplete(bytes, source);
  else if (!isPnm(bytes)) throw InputError(source, "not a PNG, JPEG or PNM image");
  cv::Mat img;
  try {
    img = cv::imdecode(cv::Mat(1, int(bytes.size()), CV_8UC1, const_cast<uint8_t*>(bytes.data())), flags);
  } catch (const cv::Exception& e) {
    throw InputError(source, std::string("corrupt image: ") + e.err);
  }
  if (img.empty()) throw InputError(source, "corrupt image: the decoder could not read it");
  return img;
}

std::string describe(const cv::Mat& m) {
  const char* depth = m.depth() == CV_8U ? "8-bit" : m.depth() == CV_16U ? "16-bit" : "non-integer";
  return std::string(depth) + " with " + std::to_string(m.channels()) + " channel(s)";
}

}  // namespace

cv::Mat decodeDepthImage(const std::vector<uint8_t>& bytes, const std::string& source) {
  cv::Mat img = decode(bytes, source, cv::IMREAD_UNCHANGED | cv::IMREAD_ANYDEPTH);
  if (img.type() != CV_16UC1)
    throw InputError(source, "depth image must be 16-bit single-channel, this one is " + describe(img));
  return img;
}

cv::Mat decodeColorImage(const std::vector<uint8_t>& bytes, const std::string& source) {
  cv::Mat img = decode(bytes, source, cv::IMREAD_UNCHANGED);
  if (img.depth() != CV_8U)
    throw InputError(source, "colour image must be 8-bit, this one is " + describe(img));
  if (img.channels() == 1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
  else if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
  else if (img.channels() != 3)
    throw InputError(source, "colour image has " + std::to_string(img.channels()) + " channels");
  return img;
}

cv::Mat loadDepthImage(const std::filesystem::path& path) {
  return decodeDepthImage(readBytes(path), path.string());
}

cv::Mat loadColorImage(const std::filesystem::path& path) {
  return decodeColorImage(readBytes(path), path.string());
}

cv::Size readImageSize(const std::filesystem::path& path) {
  // Header-only for PNG (IHDR is the first chunk); otherwise decode.
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::error_code ec;
    throw InputError(path, std::filesystem::exists(path, ec) ? "cannot open for reading" : "file does not exist");
  }
  uint8_t head[24] = {};
  in.read(reinterpret_cast<char*>(head), sizeof head);
  if (in.gcount() == 24 && std::memcmp(head, kPngSignature, 8) == 0 && std::memcmp(head + 12, "IHDR", 4) == 0) {
    auto be32 = [&](int o) {
      return int((uint32_t(head[o]) << 24) | (uint32_t(head[o + 1]) << 16) | (uint32_t(head[o + 2]) << 8) | head[o + 3]);
    };
    return cv::Size(be32(16), be32(20));
  }
  return decode(readBytes(path), path.string(), cv::IMREAD_UNCHANGED | cv::IMREAD_ANYDEPTH).size();
}

}  // namespace facet
