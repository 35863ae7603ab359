// Checked image loading (core/image_io.h) on real files written to a temp
// folder: good images decode to the pixels written; every broken one is an
// InputError naming the file, never a crash or a silently grey image.
#include "core/image_io.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <random>

#include "test_support.h"

namespace facet {
namespace {

using test::TempDir;

class ImageIo : public ::testing::Test {
 protected:
  void SetUp() override {
    depth16_ = cv::Mat(48, 64, CV_16UC1);
    for (int v = 0; v < depth16_.rows; ++v)
      for (int u = 0; u < depth16_.cols; ++u) depth16_.at<uint16_t>(v, u) = uint16_t(1000 + 37 * u + 911 * v);
    color8_ = cv::Mat(48, 64, CV_8UC3);
    for (int v = 0; v < color8_.rows; ++v)
      for (int u = 0; u < color8_.cols; ++u) color8_.at<cv::Vec3b>(v, u) = cv::Vec3b(uint8_t(4 * u), uint8_t(5 * v), 200);
    ASSERT_TRUE(cv::imwrite(path("depth16.png").string(), depth16_));
    ASSERT_TRUE(cv::imwrite(path("color8.png").string(), color8_));
    ASSERT_TRUE(cv::imwrite(path("color.jpg").string(), color8_, {cv::IMWRITE_JPEG_QUALITY, 95}));
  }
  std::filesystem::path path(const std::string& name) const { return dir_ / name; }
  // Writes the first half of `from` as `to`.
  std::filesystem::path truncated(const std::string& from, const std::string& to) const {
    auto bytes = test::readBytes(path(from));
    bytes.resize(bytes.size() / 2);
    test::writeBytes(path(to), bytes);
    return path(to);
  }

  TempDir dir_;
  cv::Mat depth16_, color8_;
};

double maxAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  double m = 0;
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  cv::minMaxLoc(diff.reshape(1), nullptr, &m);
  return m;
}

TEST_F(ImageIo, Loads16BitPngDepthExactly) {
  const cv::Mat d = loadDepthImage(path("depth16.png"));
  ASSERT_EQ(d.type(), CV_16UC1);
  ASSERT_EQ(d.size(), depth16_.size());
  EXPECT_EQ(cv::countNonZero(d != depth16_), 0);
  EXPECT_EQ(readImageSize(path("depth16.png")), cv::Size(64, 48));
}

TEST_F(ImageIo, Loads16BitPgmDepth) {
  ASSERT_TRUE(cv::imwrite(path("depth16.pgm").string(), depth16_));
  const cv::Mat d = loadDepthImage(path("depth16.pgm"));
  ASSERT_EQ(d.type(), CV_16UC1);
  EXPECT_EQ(cv::countNonZero(d != depth16_), 0);
  EXPECT_EQ(readImageSize(path("depth16.pgm")), cv::Size(64, 48));
}

TEST_F(ImageIo, LoadsColourPngAndJpeg) {
  const cv::Mat png = loadColorImage(path("color8.png"));
  ASSERT_EQ(png.type(), CV_8UC3);
  EXPECT_EQ(maxAbsDiff(png, color8_), 0);
  const cv::Mat jpg = loadColorImage(path("color.jpg"));
  ASSERT_EQ(jpg.type(), CV_8UC3);
  ASSERT_EQ(jpg.size(), color8_.size());
  EXPECT_LT(cv::norm(jpg, color8_, cv::NORM_L1) / double(jpg.total() * 3), 4.0);  // lossy but close
  EXPECT_EQ(readImageSize(path("color.jpg")), cv::Size(64, 48));
}

TEST_F(ImageIo, ExpandsGreyAndDropsAlpha) {
  cv::Mat grey(10, 12, CV_8UC1, cv::Scalar(77));
  ASSERT_TRUE(cv::imwrite(path("grey.png").string(), grey));
  const cv::Mat g = loadColorImage(path("grey.png"));
  ASSERT_EQ(g.type(), CV_8UC3);
  EXPECT_EQ(g.at<cv::Vec3b>(3, 4), cv::Vec3b(77, 77, 77));
  cv::Mat bgra(10, 12, CV_8UC4, cv::Scalar(10, 20, 30, 128));
  ASSERT_TRUE(cv::imwrite(path("bgra.png").string(), bgra));
  const cv::Mat c = loadColorImage(path("bgra.png"));
  ASSERT_EQ(c.type(), CV_8UC3);
  EXPECT_EQ(c.at<cv::Vec3b>(9, 11), cv::Vec3b(10, 20, 30));
}

TEST_F(ImageIo, DecodesFromMemory) {
  const auto bytes = test::readBytes(path("depth16.png"));
  const cv::Mat d = decodeDepthImage(bytes, "in-memory.png");
  EXPECT_EQ(cv::countNonZero(d != depth16_), 0);
  EXPECT_INPUT_ERROR(decodeColorImage({}, "nothing.png"), "nothing.png", "empty");
}

TEST_F(ImageIo, TruncatedPngIsAnError) {
  const auto p = truncated("depth16.png", "cut.png");
  EXPECT_INPUT_ERROR(loadDepthImage(p), p.string(), "truncated");
  const auto c = truncated("color8.png", "cut-color.png");
  EXPECT_INPUT_ERROR(loadColorImage(c), c.string(), "truncated");
  // Cut right after the signature and in the middle of the IHDR chunk.
  auto bytes = test::readBytes(path("depth16.png"));
  for (size_t n : {size_t(8), size_t(12), size_t(20), bytes.size() - 1}) {
    test::writeBytes(path("short.png"), std::vector<uint8_t>(bytes.begin(), bytes.begin() + long(n)));
    EXPECT_INPUT_ERROR(loadDepthImage(path("short.png")), "short.png", "truncated") << n << " bytes";
  }
}

TEST_F(ImageIo, TruncatedJpegIsAnError) {
  const auto p = truncated("color.jpg", "cut.jpg");
  EXPECT_INPUT_ERROR(loadColorImage(p), p.string(), "truncated");
  EXPECT_INPUT_ERROR(loadDepthImage(p), p.string(), "truncated");
}

TEST_F(ImageIo, CorruptPngDataIsAnError) {
  // IEND is intact, but the compressed pixel data (IDAT) is overwritten.
  auto bytes = test::readBytes(path("color8.png"));
  size_t idat = 0;
  for (size_t i = 8; i + 4 < bytes.size(); ++i)
    if (std::equal(bytes.begin() + long(i), bytes.begin() + long(i) + 4, "IDAT")) { idat = i; break; }
  ASSERT_GT(idat, 0u);
  for (size_t i = idat + 4; i < idat + 60 && i < bytes.size() - 12; ++i) bytes[i] = uint8_t(0x5A ^ i);
  test::writeBytes(path("corrupt.png"), bytes);
  EXPECT_INPUT_ERROR(loadColorImage(path("corrupt.png")), "corrupt.png", "corrupt");
}

TEST_F(ImageIo, HugeDeclaredSizeIsAnErrorNotAnAllocation) {
  // Found by fuzz_image: a 100-byte PPM claiming 2055x205526 pixels made
  // OpenCV allocate 2.5 GB before reading a single pixel.
  std::string ppm = "P6\n2055\n205526\n52\n";
  ppm += std::string(80, '\x11');
  test::writeText(path("huge.ppm"), ppm);
  EXPECT_INPUT_ERROR(loadColorImage(path("huge.ppm")), "huge.ppm", "2055x205526");
  // Also found by it: OpenCV ends a header number at any character, so
  // "41125:" must not slip past as an unparsed header.
  test::writeText(path("odd.ppm"), std::string("P6\n41125:\n20526\x17\n2\rQ\r\0\r", 20));
  EXPECT_INPUT_ERROR(loadColorImage(path("odd.ppm")), "odd.ppm", "corrupt PNM header");
  // A PNG whose IHDR says 65536 columns.
  auto png = test::readBytes(path("depth16.png"));
  png[16] = 0, png[17] = 1, png[18] = 0, png[19] = 0;
  test::writeBytes(path("huge.png"), png);
  EXPECT_INPUT_ERROR(loadDepthImage(path("huge.png")), "huge.png", "65536x48");
  // A JPEG whose start-of-frame says 60000x60000.
  auto jpg = test::readBytes(path("color.jpg"));
  size_t sof = 0;
  for (size_t i = 2; i + 9 < jpg.size(); ++i)
    if (jpg[i] == 0xFF && (jpg[i + 1] == 0xC0 || jpg[i + 1] == 0xC2)) { sof = i; break; }
  ASSERT_GT(sof, 0u);
  jpg[sof + 5] = 0xEA, jpg[sof + 6] = 0x60, jpg[sof + 7] = 0xEA, jpg[sof + 8] = 0x60;
  test::writeBytes(path("huge.jpg"), jpg);
  EXPECT_INPUT_ERROR(loadColorImage(path("huge.jpg")), "huge.jpg", "60000x60000");
  // libjpeg skips stray bytes before a marker; the size check must too.
  // (Inserted after the first segment, APP0, which starts at byte 2.)
  const auto withStrayBytes = [](std::vector<uint8_t> b) {
    const size_t after_app0 = 4 + ((size_t(b[4]) << 8) | b[5]);
    const std::string junk = "xyz";
    b.insert(b.begin() + long(after_app0), junk.begin(), junk.end());
    return b;
  };
  ASSERT_EQ(jpg[3], 0xE0);
  test::writeBytes(path("stray.jpg"), withStrayBytes(jpg));
  EXPECT_INPUT_ERROR(loadColorImage(path("stray.jpg")), "stray.jpg", "60000x60000");
  // Unpatched, the same stray bytes still decode.
  const cv::Mat stray_ok = decodeColorImage(withStrayBytes(test::readBytes(path("color.jpg"))), "stray-ok.jpg");
  EXPECT_EQ(stray_ok.size(), cv::Size(64, 48));
}

TEST_F(ImageIo, TruncatedPnmIsAnError) {
  ASSERT_TRUE(cv::imwrite(path("depth16.pgm").string(), depth16_));
  auto bytes = test::readBytes(path("depth16.pgm"));
  bytes.resize(bytes.size() - 10);
  test::writeBytes(path("cut.pgm"), bytes);
  EXPECT_INPUT_ERROR(loadDepthImage(path("cut.pgm")), "cut.pgm", "truncated");
  test::writeText(path("header-only.pgm"), "P5\n# a comment\n64 48\n65535\n");
  EXPECT_INPUT_ERROR(loadDepthImage(path("header-only.pgm")), "header-only.pgm", "truncated");
}

TEST_F(ImageIo, GarbageBytesAreAnError) {
  std::mt19937 rng(1234);
  std::vector<uint8_t> junk(4096);
  for (auto& b : junk) b = uint8_t(rng());
  junk[0] = 'G';  // not accidentally a magic number
  test::writeBytes(path("junk.png"), junk);
  EXPECT_INPUT_ERROR(loadDepthImage(path("junk.png")), "junk.png", "not a PNG, JPEG or PNM");
  EXPECT_INPUT_ERROR(loadColorImage(path("junk.png")), "junk.png", "not a PNG, JPEG or PNM");
  // Right magic numbers followed by junk.
  const std::vector<std::vector<uint8_t>> heads = {
      {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'}, {0xFF, 0xD8, 0xFF}, {'P', '5', '\n'}, {'P', '6'}};
  for (const auto& head : heads) {
    std::vector<uint8_t> b = junk;
    std::copy(head.begin(), head.end(), b.begin());
    b.push_back(0xFF), b.push_back(0xD9);  // a JPEG end marker, so it is not "truncated"
    test::writeBytes(path("magic.bin"), b);
    EXPECT_INPUT_ERROR(loadDepthImage(path("magic.bin")), "magic.bin");
    EXPECT_INPUT_ERROR(loadColorImage(path("magic.bin")), "magic.bin");
  }
  EXPECT_INPUT_ERROR(decodeDepthImage(junk, "junk-bytes"), "junk-bytes");
}

TEST_F(ImageIo, EmptyMissingAndFolderAreErrors) {
  test::writeBytes(path("empty.png"), {});
  EXPECT_INPUT_ERROR(loadDepthImage(path("empty.png")), path("empty.png").string(), "empty");
  EXPECT_INPUT_ERROR(loadColorImage(path("empty.png")), path("empty.png").string(), "empty");
  EXPECT_INPUT_ERROR(readImageSize(path("empty.png")), path("empty.png").string(), "empty");
  EXPECT_INPUT_ERROR(loadDepthImage(path("missing.png")), path("missing.png").string(), "does not exist");
  EXPECT_INPUT_ERROR(loadColorImage(path("missing.png")), path("missing.png").string(), "does not exist");
  EXPECT_INPUT_ERROR(readImageSize(path("missing.png")), path("missing.png").string(), "does not exist");
  std::filesystem::create_directory(path("folder.png"));
  EXPECT_INPUT_ERROR(loadDepthImage(path("folder.png")), path("folder.png").string(), "not a regular file");
}

TEST_F(ImageIo, WrongBitDepthIsAnError) {
  // An 8-bit PNG is not a depth image: a user must be told, not get depth/256.
  EXPECT_INPUT_ERROR(loadDepthImage(path("color8.png")), path("color8.png").string(), "16-bit", "8-bit");
  cv::Mat grey8(10, 10, CV_8UC1, cv::Scalar(3));
  ASSERT_TRUE(cv::imwrite(path("grey8.png").string(), grey8));
  EXPECT_INPUT_ERROR(loadDepthImage(path("grey8.png")), "grey8.png", "16-bit");
  EXPECT_INPUT_ERROR(loadDepthImage(path("color.jpg")), "color.jpg", "16-bit");
  cv::Mat rgb16(10, 10, CV_16UC3, cv::Scalar(1000, 2000, 3000));
  ASSERT_TRUE(cv::imwrite(path("rgb16.png").string(), rgb16));
  EXPECT_INPUT_ERROR(loadDepthImage(path("rgb16.png")), "rgb16.png", "single-channel", "3 channel");
  // And a 16-bit depth image is not a colour image.
  EXPECT_INPUT_ERROR(loadColorImage(path("depth16.png")), path("depth16.png").string(), "8-bit");
}

}  // namespace
}  // namespace facet
