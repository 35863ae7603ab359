#include "core/camera.h"

#include <cmath>

#include "core/error.h"

namespace facet {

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
                             const RgbdCalibration& calib) {
  CV_Assert(depth_raw.type() == CV_16UC1 && color_bgr.type() == CV_8UC3);
  if (calib.registered() && color_bgr.size() == depth_raw.size()) return color_bgr;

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

  cv::Mat out(depth_raw.size(), CV_8UC3, cv::Scalar::all(0));
  const int cw = color_bgr.cols, ch = color_bgr.rows;
  for (int v = 0; v < depth_raw.rows; ++v) {
    const uint16_t* drow = depth_raw.ptr<uint16_t>(v);
    cv::Vec3b* orow = out.ptr<cv::Vec3b>(v);
    const float yn = float((v - d.cy) / d.fy);
    for (int u = 0; u < depth_raw.cols; ++u) {
      const int raw = drow[u];
      if (raw == 0 || raw >= invalid_at) continue;
      const float z = raw * inv_units;
      const Eigen::Vector3f p(float((u - d.cx) / d.fx) * z, yn * z, z);
      const Eigen::Vector3f q = R * p + t;
      if (q.z() <= 1e-6f) continue;
      const float uc = cfx * q.x() / q.z() + ccx, vc = cfy * q.y() / q.z() + ccy;
      if (!(uc >= 0.f && vc >= 0.f && uc <= cw - 1 && vc <= ch - 1)) continue;
      const int u0 = std::min(int(uc), cw - 2 < 0 ? 0 : cw - 2);
      const int v0 = std::min(int(vc), ch - 2 < 0 ? 0 : ch - 2);
      const int u1 = std::min(u0 + 1, cw - 1), v1 = std::min(v0 + 1, ch - 1);
      const float a = uc - u0, b = vc - v0;
      const cv::Vec3b& p00 = color_bgr.at<cv::Vec3b>(v0, u0);
      const cv::Vec3b& p01 = color_bgr.at<cv::Vec3b>(v0, u1);
      const cv::Vec3b& p10 = color_bgr.at<cv::Vec3b>(v1, u0);
      const cv::Vec3b& p11 = color_bgr.at<cv::Vec3b>(v1, u1);
      for (int k = 0; k < 3; ++k) {
        const float val = (1 - b) * ((1 - a) * p00[k] + a * p01[k]) + b * ((1 - a) * p10[k] + a * p11[k]);
        orow[u][k] = cv::saturate_cast<uint8_t>(val);
      }
    }
  }
  return out;
}

}  // namespace facet
