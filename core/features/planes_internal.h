// Helpers shared by the PlaneSegmenter's source files (planes.cpp,
// plane_fit.cpp); not part of the API.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace facet::features::internal {

constexpr double kDegToRad = M_PI / 180.0;

// The symmetric 3 x 3 matrix of the moments xx xy xz yy yz zz.
inline Eigen::Matrix3d momentsToMatrix(const double* ss) {
  Eigen::Matrix3d m;
  m << ss[0], ss[1], ss[2], ss[1], ss[3], ss[4], ss[2], ss[4], ss[5];
  return m;
}

}  // namespace facet::features::internal
