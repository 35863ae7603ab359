// libFuzzer target: readIntrinsicsMatrix (7-Scenes camera-intrinsics.txt).
#include "core/text_formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  facet::fuzz::expectOnlyInputError([&] {
    auto in = facet::fuzz::stream(data, size);
    const facet::PinholeIntrinsics k = facet::readIntrinsicsMatrix(in, "fuzz-input", 640, 480);
    k.check("accepted intrinsics");  // what was accepted must pass its own check
  });
  return 0;
}
