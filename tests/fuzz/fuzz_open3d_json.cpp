// libFuzzer target: readOpen3dIntrinsics (Open3D PinholeCameraIntrinsic JSON).
#include "core/text_formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  facet::fuzz::expectOnlyInputError([&] {
    auto in = facet::fuzz::stream(data, size);
    facet::readOpen3dIntrinsics(in, "fuzz-input").check("accepted intrinsics");
  });
  return 0;
}
