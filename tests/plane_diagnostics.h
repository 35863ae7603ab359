// Why a detected plane's estimate is off: tests/planes_test.cpp prints this
// for the planes whose NEES exceeds 20 (FACET_PLANES_NEES=1). The plane is
// refitted to a chosen set of pixels by two estimators:
//  - total least squares along the normal, weights 1 / sigma_n^2 (what the
//    segmenter does);
//  - least squares of inverse depth on (x/z, y/z, 1), which is the maximum-
//    likelihood fit when the noise is in disparity alone (the synthetic
//    sensor's). TLS leans a narrow strip seen at a grazing angle towards the
//    rays by degrees; this fit does not, but a foreign pixel pulls it harder.
// Two pixel sets tell the causes apart: the segment's pixels on the surface,
// and all the surface's valid pixels. If both estimators are off on the
// segment's pixels but the inverse-depth fit is right on all of them, the
// pixels were selected by a wrong plane. If the segment's own pixels fit well
// but the segment does not, foreign pixels (under-segmentation) tilt it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/features/depth_noise.h"
#include "core/point_cloud.h"

namespace facet::test {

struct PlaneRefit {
  int pixels = 0;
  double tls_err_deg = NAN, inverse_depth_err_deg = NAN;
};

// take(u, v): whether pixel (u, v) is in the set; n_weight: the normal the
// TLS weights are computed with; n_true: the ground-truth normal.
template <class Take>
PlaneRefit refitPlane(const OrganizedCloud& cloud, const features::DepthNoiseModel& noise,
                      const Eigen::Vector3d& n_weight, const Eigen::Vector3d& n_true, Take take) {
  double W = 0;
  Eigen::Vector3d S1 = Eigen::Vector3d::Zero(), Xty = Eigen::Vector3d::Zero();
  Eigen::Matrix3d S2 = Eigen::Matrix3d::Zero(), XtX = Eigen::Matrix3d::Zero();
  PlaneRefit r;
  for (int v = 0; v < cloud.height; ++v)
    for (int u = 0; u < cloud.width; ++u) {
      const float* q = cloud.at(u, v);
      if (!(q[2] > 0) || !take(u, v)) continue;
      const Eigen::Vector3d p(q[0], q[1], q[2]);
      const double w = 1 / noise.varianceAlong(p, n_weight);
      W += w, S1 += w * p, S2 += w * p * p.transpose();
      const Eigen::Vector3d m(p.x() / p.z(), p.y() / p.z(), 1.0);
      XtX += m * m.transpose(), Xty += m / p.z();
      ++r.pixels;
    }
  if (r.pixels < 3) return r;
  auto angleDeg = [&](const Eigen::Vector3d& n) {
    return std::acos(std::clamp(std::abs(n.normalized().dot(n_true)), 0.0, 1.0)) * 180 / M_PI;
  };
  const Eigen::Vector3d c = S1 / W;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S2 / W - c * c.transpose());
  r.tls_err_deg = angleDeg(es.eigenvectors().col(0));
  const Eigen::Vector3d beta = XtX.ldlt().solve(Xty);  // n / rho
  if (beta.allFinite() && beta.norm() > 0) r.inverse_depth_err_deg = angleDeg(beta);
  return r;
}

}  // namespace facet::test
