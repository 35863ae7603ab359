#include "maps/ply_export.h"

#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace facet {

size_t writePly(std::ostream& out, const OrganizedCloud& cloud, const cv::Mat& color_bgr,
                const Eigen::Isometry3d& T_out_camera) {
  const bool has_color = !color_bgr.empty() && color_bgr.type() == CV_8UC3 &&
                         color_bgr.cols == cloud.width && color_bgr.rows == cloud.height;
  out << "ply\nformat binary_little_endian 1.0\ncomment written by Facet\n"
      << "element vertex " << cloud.valid_count << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  const Eigen::Matrix3f R = T_out_camera.linear().cast<float>();
  const Eigen::Vector3f t = T_out_camera.translation().cast<float>();
  size_t written = 0;
  char rec[15];
  for (int v = 0; v < cloud.height; ++v)
    for (int u = 0; u < cloud.width; ++u) {
      const float* p = cloud.at(u, v);
      if (!(p[2] == p[2])) continue;
      const Eigen::Vector3f q = R * Eigen::Vector3f(p[0], p[1], p[2]) + t;
      std::memcpy(rec, q.data(), 12);  // x86 and ARM are little-endian
      cv::Vec3b c = has_color ? color_bgr.at<cv::Vec3b>(v, u) : cv::Vec3b(160, 160, 160);
      rec[12] = char(c[2]), rec[13] = char(c[1]), rec[14] = char(c[0]);
      out.write(rec, sizeof rec);
      ++written;
    }
  return written;
}

size_t writePly(const std::filesystem::path& path, const OrganizedCloud& cloud,
                const cv::Mat& color_bgr, const Eigen::Isometry3d& T_out_camera) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  size_t n;
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InputError(path, "cannot open for writing");
    n = writePly(out, cloud, color_bgr, T_out_camera);
    out.flush();
    if (!out) {
      std::filesystem::remove(tmp);
      throw InputError(path, "write failed (disk full?)");
    }
  }
  std::filesystem::rename(tmp, path);
  return n;
}

}  // namespace facet
