// Kinect-style depth uncertainty (method.md step 2). A structured-light sensor
// measures disparity D = f b / z; Gaussian disparity noise sigma_d (here
// including the 1/8 px quantisation, sqrt(0.06^2 + 0.125^2/12) ~ 0.07 px)
// maps to sigma_z = z^2 sigma_d / (f b). The pixel position itself is known to
// sigma_px, which moves the point laterally by z sigma_px / f.
#pragma once

#include <Eigen/Core>

#include "core/camera.h"

namespace facet::features {

struct DepthNoiseOptions {
  double disparity_sigma_px = 0.07;  // incl. quantisation (see above)
  double baseline_m = 0.075;         // Kinect v1 projector-camera baseline
  double pixel_sigma_px = 0.5;       // lateral: the reading's footprint within the pixel
  void Check() const;                // throws std::invalid_argument
};

class DepthNoiseModel {
 public:
  DepthNoiseModel() = default;
  DepthNoiseModel(const PinholeIntrinsics& K, const DepthNoiseOptions& o = {});

  // Standard deviation of the depth reading at depth z (m).
  double sigmaZ(double depth_m) const { return depth_m * depth_m * z_coeff_; }

  // 3x3 covariance (m^2) of the back-projected point p_camera = z (x', y', 1)
  // of pixel (u, v): J diag(su^2, sv^2, sz^2) J^T with J = d p / d(u, v, z).
  Eigen::Matrix3d pointCovariance(const Eigen::Vector3d& p_camera) const;

  // Variance of the point along unit direction n_camera, i.e. n^T C n, in
  // closed form (cheap enough for per-pixel loops; no matrices).
  double varianceAlong(const Eigen::Vector3d& p_camera, const Eigen::Vector3d& n_camera) const {
    const double z = p_camera.z();
    const double sz = sigmaZ(z);
    // Depth noise moves the point along its ray r = p / z.
    const double nr = n_camera.dot(p_camera) / z;
    const double lx = z * lateral_u_, ly = z * lateral_v_;
    return sz * sz * nr * nr + lx * lx * n_camera.x() * n_camera.x() + ly * ly * n_camera.y() * n_camera.y();
  }

  const DepthNoiseOptions& options() const { return opt_; }

 private:
  DepthNoiseOptions opt_;
  double z_coeff_ = 0.07 / (525.0 * 0.075);  // sigma_d / (f b)
  double lateral_u_ = 0.5 / 525.0;           // sigma_px / fx
  double lateral_v_ = 0.5 / 525.0;
  double inv_fx_ = 1 / 525.0, inv_fy_ = 1 / 525.0;
};

}  // namespace facet::features
