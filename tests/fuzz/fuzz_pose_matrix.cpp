// libFuzzer target: readPoseMatrix (7-Scenes frame-NNNNNN.pose.txt).
#include <cmath>

#include "core/text_formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  facet::fuzz::expectOnlyInputError([&] {
    auto in = facet::fuzz::stream(data, size);
    const Eigen::Isometry3d T = facet::readPoseMatrix(in, "fuzz-input");
    const Eigen::Matrix3d R = T.linear();
    // Whatever was accepted is a proper rotation after orthonormalisation.
    if (!T.matrix().allFinite() || !(std::abs(R.determinant() - 1) < 1e-6)) __builtin_trap();
  });
  return 0;
}
