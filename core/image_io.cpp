#include "core/image_io.h"

#include <algorithm>
#include <cctype>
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

// The decoders allocate the image the header announces before reading any
// pixel, so a 100-byte file claiming 2000x200000 pixels would take gigabytes.
// The sides are bounded like PinholeIntrinsics::check, the area at 64 Mpx.
constexpr uint64_t kMaxImageSide = 16384;
constexpr uint64_t kMaxImagePixels = uint64_t(1) << 26;

void checkDeclaredSize(uint64_t w, uint64_t h, const char* format, const std::string& source) {
  if (w > kMaxImageSide || h > kMaxImageSide || w * h > kMaxImagePixels)
    throw InputError(source, std::string(format) + " header declares " + std::to_string(w) + "x" +
                                 std::to_string(h) + " pixels, more than an RGB-D image can be (corrupt file?)");
}

uint32_t be32(const uint8_t* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}

// IHDR must be the first chunk (checkPngComplete has checked the chunk list).
void checkPngHeader(const std::vector<uint8_t>& b, const std::string& source) {
  if (b.size() < 8 + 8 + 13 || std::memcmp(&b[12], "IHDR", 4) != 0 || be32(&b[8]) != 13)
    throw InputError(source, "corrupt PNG: the first chunk is not a valid IHDR");
  checkDeclaredSize(be32(&b[16]), be32(&b[20]), "PNG", source);
}

// Walks the JPEG markers up to the first start-of-frame (SOFn) segment the
// way libjpeg does (it skips stray bytes before a marker, so must we: a SOF
// found by the decoder but not here would escape the size check).
void checkJpegHeader(const std::vector<uint8_t>& b, const std::string& source) {
  size_t pos = 2;
  while (true) {
    while (pos < b.size() && b[pos] != 0xFF) ++pos;  // extraneous bytes
    while (pos < b.size() && b[pos] == 0xFF) ++pos;  // fill bytes
    if (pos >= b.size()) return;
    const uint8_t m = b[pos++];
    if (m == 0x00 || m == 0x01 || (m >= 0xD0 && m <= 0xD8)) continue;  // no length field
    if (m == 0xD9 || m == 0xDA || pos + 2 > b.size()) return;  // no SOF before the scan: the decoder fails
    const size_t len = (size_t(b[pos]) << 8) | b[pos + 1];
    const bool sof = m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
    if (sof) {
      if (len < 7 || pos + 7 > b.size()) throw InputError(source, "corrupt JPEG: start-of-frame segment is cut");
      const uint64_t h = (uint64_t(b[pos + 3]) << 8) | b[pos + 4];
      const uint64_t w = (uint64_t(b[pos + 5]) << 8) | b[pos + 6];
      checkDeclaredSize(w, h, "JPEG", source);
      return;
    }
    if (len < 2) return;  // the decoder rejects a bogus length
    pos += len;
  }
}

// Netpbm: "P<n>" width height [maxval], each followed by whitespace, with
// '#' comments between; the binary kinds then need width x height samples.
// Read strictly: a header understood only by the decoder (OpenCV ends a
// number at any character) would escape the size check.
void checkPnmHeader(const std::vector<uint8_t>& b, const std::string& source) {
  const int kind = b[1] - '0';
  const int fields = (kind == 1 || kind == 4) ? 2 : 3;
  uint64_t v[3] = {0, 0, 0};
  size_t pos = 2;
  auto corrupt = [&] { throw InputError(source, "corrupt PNM header (expected \"P" + std::to_string(kind) +
                                                    " width height" + (fields == 3 ? " maxval" : "") + "\")"); };
  for (int f = 0; f < fields; ++f) {
    if (pos >= b.size() || !(std::isspace(b[pos]) || b[pos] == '#')) corrupt();
    while (pos < b.size() && (std::isspace(b[pos]) || b[pos] == '#')) {
      if (b[pos] == '#')
        while (pos < b.size() && b[pos] != '\n' && b[pos] != '\r') ++pos;
      else
        ++pos;
    }
    if (pos >= b.size() || !std::isdigit(b[pos])) corrupt();
    while (pos < b.size() && std::isdigit(b[pos])) {
      v[f] = std::min<uint64_t>(v[f] * 10 + uint64_t(b[pos] - '0'), uint64_t(1) << 40);
      ++pos;
    }
  }
  if (pos >= b.size() || !std::isspace(b[pos])) corrupt();  // one whitespace, then the pixels
  ++pos;
  checkDeclaredSize(v[0], v[1], "PNM", source);
  const uint64_t samples = v[0] * v[1] * (kind == 3 || kind == 6 ? 3 : 1);
  uint64_t need = samples;  // ASCII kinds: at least a character per sample
  if (kind == 4) need = (v[0] + 7) / 8 * v[1];
  if (kind == 5 || kind == 6) need = samples * (v[2] > 255 ? 2 : 1);
  if (need > b.size() - pos)
    throw InputError(source, "PNM is truncated (the header announces " + std::to_string(v[0]) + "x" +
                                 std::to_string(v[1]) + " pixels, the file holds fewer)");
}

cv::Mat decode(const std::vector<uint8_t>& bytes, const std::string& source, int flags) {
  if (bytes.empty()) throw InputError(source, "file is empty");
  if (isPng(bytes)) {
    checkPngComplete(bytes, source);
    checkPngHeader(bytes, source);
  } else if (isJpeg(bytes)) {
    checkJpegComplete(bytes, source);
    checkJpegHeader(bytes, source);
  } else if (isPnm(bytes)) {
    checkPnmHeader(bytes, source);
  } else {
    throw InputError(source, "not a PNG, JPEG or PNM image");
  }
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
