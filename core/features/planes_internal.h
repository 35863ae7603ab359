// Helpers shared by the PlaneSegmenter's source files (planes.cpp,
// plane_fit.cpp, plane_step*.cpp); not part of the API.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace facet::features::internal {

constexpr double kDegToRad = M_PI / 180.0;

// Step split (plane_step.cpp, plane_step_isolated.cpp): block side (px), and
// how many blocks away a part's surroundings are first probed.
constexpr int kStepBlockPx = 4;
constexpr int kStepRingBlocks = 3;

// The symmetric 3 x 3 matrix of the moments xx xy xz yy yz zz.
inline Eigen::Matrix3d momentsToMatrix(const double* ss) {
  Eigen::Matrix3d m;
  m << ss[0], ss[1], ss[2], ss[1], ss[3], ss[4], ss[2], ss[4], ss[5];
  return m;
}

// The 4 x 4 moments [sum p p^T, sum p; sum p^T, n] (weighted or not) from
// the second moments xx..zz, the first moments and the count (or weight).
inline Eigen::Matrix4d momentMatrix(const double* ss, const double* s, double n) {
  Eigen::Matrix4d M;
  M.topLeftCorner<3, 3>() = momentsToMatrix(ss);
  M.topRightCorner<3, 1>() = Eigen::Vector3d(s[0], s[1], s[2]);
  M.bottomLeftCorner<1, 3>() = M.topRightCorner<3, 1>().transpose();
  M(3, 3) = n;
  return M;
}

}  // namespace facet::features::internal
