// libFuzzer target: readTumTrajectory (TUM groundtruth.txt) and interpolatePose.
#include <cmath>

#include "core/text_formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  facet::fuzz::expectOnlyInputError([&] {
    auto in = facet::fuzz::stream(data, size);
    const auto traj = facet::readTumTrajectory(in, "fuzz-input");
    for (const auto& p : traj) {
      const Eigen::Matrix3d R = p.T_world_camera.linear();
      if (!(std::abs(R.determinant() - 1) < 1e-6)) __builtin_trap();  // a rotation
    }
    if (traj.size() >= 2) {
      Eigen::Isometry3d T;
      const double t = 0.5 * (traj.front().timestamp_s + traj.back().timestamp_s);
      if (facet::interpolatePose(traj, t, 1e300, &T) && !T.matrix().allFinite()) __builtin_trap();
    }
  });
  return 0;
}
