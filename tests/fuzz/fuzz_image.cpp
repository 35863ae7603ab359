// libFuzzer target: decodeDepthImage and decodeColorImage (PNG, JPEG, PNM
// bytes as read from a recording).
#include <vector>

#include "core/image_io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  facet::fuzz::expectOnlyInputError([&] {
    const cv::Mat d = facet::decodeDepthImage(bytes, "fuzz-input");
    if (d.type() != CV_16UC1 || d.empty()) __builtin_trap();
  });
  facet::fuzz::expectOnlyInputError([&] {
    const cv::Mat c = facet::decodeColorImage(bytes, "fuzz-input");
    if (c.type() != CV_8UC3 || c.empty()) __builtin_trap();
  });
  return 0;
}
