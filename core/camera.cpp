#include "core/camera.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"

namespace facet {

bool compatibleDepthCameras(const PinholeIntrinsics& a, const PinholeIntrinsics& b) {
  return a.width == b.width && a.height == b.height && std::abs(a.fx - b.fx) <= 0.01 * a.fx &&
         std::abs(a.fy - b.fy) <= 0.01 * a.fy && std::abs(a.cx - b.cx) <= 0.01 * a.width &&
         std::abs(a.cy - b.cy) <= 0.01 * a.height;
}

void PinholeIntrinsics::check(const std::string& source) const {
  auto bad = [&](const std::string& what) { throw InputError(source, "invalid intrinsics: " + what); };
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    bad("image size " + std::to_string(width) + "x" + std::to_string(height) + " is out of range");
  if (!(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0))
    bad("focal lengths must be positive and finite");
  if (!(std::isfinite(cx) && std::isfinite(cy)))
    bad("principal point must be finite");
}

Eigen::Matrix3d PinholeIntrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

bool PinholeIntrinsics::operator==(const PinholeIntrinsics& o) const {
  return width == o.width && height == o.height && fx == o.fx && fy == o.fy && cx == o.cx &&
         cy == o.cy;
}

PinholeIntrinsics PinholeIntrinsics::scaled(int new_width, int new_height) const {
  PinholeIntrinsics out = *this;
  const double sx = double(new_width) / width, sy = double(new_height) / height;
  out.width = new_width;
  out.height = new_height;
  out.fx *= sx;
  out.fy *= sy;
  // Pixel centres sit at integers, so the scaling is about (-0.5, -0.5).
  out.cx = (cx + 0.5) * sx - 0.5;
  out.cy = (cy + 0.5) * sy - 0.5;
  return out;
}

bool RgbdCalibration::registered() const {
  return depth == color && T_color_depth.isApprox(Eigen::Isometry3d::Identity(), 1e-12);
}

void RgbdCalibration::check(const std::string& source) const {
  depth.check(source);
  color.check(source);
  if (!(std::isfinite(depth_units_per_m) && depth_units_per_m > 0))
    throw InputError(source, "depth units per metre must be positive");
  if (!T_color_depth.matrix().allFinite())
    throw InputError(source, "depth-to-colour transform is not finite");
  const Eigen::Matrix3d R = T_color_depth.linear();
  if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0)
    throw InputError(source, "depth-to-colour rotation is not a rotation");
}

cv::Mat registerColorToDepth(const cv::Mat& depth_raw, const cv::Mat& color_bgr,
                             const RgbdCalibration& calib, cv::Mat* valid) {
  CV_Assert(depth_raw.type() == CV_16UC1 && color_bgr.type() == CV_8UC3);
  if (calib.registered() && color_bgr.size() == depth_raw.size()) {
    if (valid) valid->release();
    return color_bgr;
  }
  if (valid) valid->create(depth_raw.size(), CV_8UC1), valid->setTo(0);

  const PinholeIntrinsics& d = calib.depth;
  const PinholeIntrinsics& c = calib.color;
  const Eigen::Matrix3f R = calib.T_color_depth.linear().cast<float>();
  const Eigen::Vector3f t = calib.T_color_depth.translation().cast<float>();
  const float inv_units = float(1.0 / calib.depth_units_per_m);
  const int invalid_at = calib.depth_invalid_at_or_above;
  // The colour intrinsics describe calib.color.width; scale if the image differs.
  const float sx = float(color_bgr.cols) / c.width, sy = float(color_bgr.rows) / c.height;
  const float cfx = float(c.fx) * sx, cfy = float(c.fy) * sy;
  const float ccx = float((c.cx + 0.5) * sx - 0.5), ccy = float((c.cy + 0.5) * sy - 0.5);

  // q = R (x, y, z) + t = z (R (rx_u, ry_v, 1)) + t = z (a_u + b_v) + t with
  // a_u = R.col(0) rx_u and b_v = R.col(1) ry_v + R.col(2): two small tables
  // replace a matrix product per pixel.
  std::vector<Eigen::Vector3f> a(depth_raw.cols), b(depth_raw.rows);
  for (int u = 0; u < depth_raw.cols; ++u) a[u] = R.col(0) * float((u - d.cx) / d.fx);
  for (int v = 0; v < depth_raw.rows; ++v) b[v] = R.col(1) * float((v - d.cy) / d.fy) + R.col(2);

  cv::Mat out(depth_raw.size(), CV_8UC3, cv::Scalar::all(0));
  const int cw = color_bgr.cols, ch = color_bgr.rows;
  if (cw < 2 || ch < 2) return out;
  const size_t step = color_bgr.step;
  for (int v = 0; v < depth_raw.rows; ++v) {
    const uint16_t* drow = depth_raw.ptr<uint16_t>(v);
    uint8_t* orow = out.ptr<uint8_t>(v);
    uint8_t* mrow = valid ? valid->ptr<uint8_t>(v) : nullptr;
    const Eigen::Vector3f bv = b[v];
    for (int u = 0; u < depth_raw.cols; ++u) {
      const int raw = drow[u];
      if (raw == 0 || raw >= invalid_at) continue;
      const float z = raw * inv_units;
      const Eigen::Vector3f q = z * (a[u] + bv) + t;
      if (q.z() <= 1e-6f) continue;
      const float iz = 1.f / q.z();
      float uc = cfx * q.x() * iz + ccx, vc = cfy * q.y() * iz + ccy;
      // Pixel centres sit at integers, so the image covers [-0.5, w - 0.5):
      // a point in a border pixel's outer half (or a float-rounding hair
      // outside its centre) still takes that pixel's colour.
      if (!(uc >= -0.5f && vc >= -0.5f && uc < cw - 0.5f && vc < ch - 0.5f)) continue;
      uc = std::min(std::max(uc, 0.f), float(cw - 1));
      vc = std::min(std::max(vc, 0.f), float(ch - 1));
      const int u0 = std::min(int(uc), cw - 2), v0 = std::min(int(vc), ch - 2);
      const float fa = uc - u0, fb = vc - v0;
      const float w00 = (1 - fa) * (1 - fb), w01 = fa * (1 - fb), w10 = (1 - fa) * fb, w11 = fa * fb;
      const uint8_t* p0 = color_bgr.data + size_t(v0) * step + 3 * size_t(u0);
      const uint8_t* p1 = p0 + step;
      for (int k = 0; k < 3; ++k)
        orow[3 * u + k] = uint8_t(w00 * p0[k] + w01 * p0[3 + k] + w10 * p1[k] + w11 * p1[3 + k] + 0.5f);
      if (mrow) mrow[u] = 255;
    }
  }
  return out;
}

}  // namespace facet
