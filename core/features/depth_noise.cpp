#include "core/features/depth_noise.h"

#include <stdexcept>

namespace facet::features {

void DepthNoiseOptions::Check() const {
  if (!(disparity_sigma_px > 0)) throw std::invalid_argument("depth noise: disparity_sigma_px must be > 0");
  if (!(baseline_m > 0)) throw std::invalid_argument("depth noise: baseline_m must be > 0");
  if (!(pixel_sigma_px >= 0)) throw std::invalid_argument("depth noise: pixel_sigma_px must be >= 0");
}

DepthNoiseModel::DepthNoiseModel(const PinholeIntrinsics& K, const DepthNoiseOptions& o) : opt_(o) {
  o.Check();
  if (!(K.fx > 0) || !(K.fy > 0)) throw std::invalid_argument("depth noise: focal lengths must be > 0");
  // The disparity is measured along the image rows, so fx is the f in f b.
  z_coeff_ = o.disparity_sigma_px / (K.fx * o.baseline_m);
  lateral_u_ = o.pixel_sigma_px / K.fx;
  lateral_v_ = o.pixel_sigma_px / K.fy;
  inv_fx_ = 1 / K.fx;
  inv_fy_ = 1 / K.fy;
}

Eigen::Matrix3d DepthNoiseModel::pointCovariance(const Eigen::Vector3d& p) const {
  const double z = p.z();
  Eigen::Matrix3d J;  // columns: d p / du, d p / dv, d p / dz
  J << z * inv_fx_, 0, p.x() / z, 0, z * inv_fy_, p.y() / z, 0, 0, 1;
  const double su = opt_.pixel_sigma_px, sz = sigmaZ(z);
  const Eigen::Vector3d var(su * su, su * su, sz * sz);
  return J * var.asDiagonal() * J.transpose();
}

}  // namespace facet::features
