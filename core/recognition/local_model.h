// Local models and maps (method.md step 6).
//
// A local model is the features of one RGB-D image, or of several images
// taken from one viewpoint at different viewing angles fused into one frame
// (a wider field of view): planar surface segments with their (s1, s2, rho)
// covariance, in-plane extent and colour histogram, and 3-D line segments.
// A query image becomes a LocalModel too (T_map_model unused), so scene and
// model features have one type and one set of helpers.
//
// A Map is the local models with their poses in the map frame, the camera
// they were built with and the parameter values used. Storage lives in
// maps/map_file.h; this header knows nothing of files.
//
// Frames: every feature is in its local model's frame ("model" = the
// camera frame of the model's reference image: x right, y down, z forward,
// metres). Plane convention as features::PlaneSegment: n . p = rho with n
// towards the camera, so rho < 0.
#pragma once
#include <Eigen/Geometry>
#include <Eigen/StdVector>
#include <cstdint>
#include <string>
#include <vector>
#include "core/camera.h"
#include "core/descriptors/histogram.h"

namespace facet::recognition {

struct ModelSurface {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();  // unit normal, model frame
  double rho_m = 0;                              // n . p = rho
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();
  // S_F: columns are the surface frame's axes in the model frame; z = n,
  // origin at the centroid.
  Eigen::Matrix3d R_model_surface = Eigen::Matrix3d::Identity();
  // Covariance of (s1, s2, rho) as features::PlaneSegment (rad^2, m^2).
  Eigen::Matrix3d cov_s1_s2_rho = Eigen::Matrix3d::Identity();
  // In-plane extent about the centroid along S_F's x and y axes (m):
  // [x_min, x_max, y_min, y_max] of the segment's points.
  Eigen::Vector4d extent_m = Eigen::Vector4d::Zero();
  int pixel_count = 0;
  double area_m2 = 0;
  // Ranking weight (larger: tried first in hypothesis generation); see
  // rankSurfaces().
  double informativeness = 0;
  descriptors::Histogram descriptor;  // empty: none (prunes nothing)
  // A few points spread over the segment's pixels, on its plane (model
  // frame): the free-space test projects them into a query (recognizer.h).
  std::vector<Eigen::Vector3f> samples_m;
  // For drawing and export (maps only; queries skip them for speed): the
  // segment's triangulated outline in the model frame (3 indices per
  // triangle) and its mean colour (sRGB, 0..1; zero when the image had no
  // colour).
  std::vector<Eigen::Vector3f> outline_m;
  std::vector<uint32_t> outline_triangles;
  Eigen::Vector3f mean_rgb = Eigen::Vector3f::Zero();
  // The operator's flags (maps/map_edit.h): an ignored surface (a person, a
  // moved chair) takes no part in recognition; a label is free text.
  bool ignored = false;
  std::string label;
};

// The nearest depth in each block of an image: what the camera saw through.
// A point that projects into a block and lies clearly in front of the block's
// nearest reading would have hidden it (unless the point is gone).
struct DepthThumbnail {
  int width = 0, height = 0;  // blocks
  int block_px = 8;
  double fx = 0, fy = 0, cx = 0, cy = 0;  // of the block grid (pixel / block_px)
  std::vector<float> min_depth_m;          // width * height, 0 = no reading in the block
  bool empty() const { return min_depth_m.empty(); }
};

struct ModelLine {
  Eigen::Vector3d p0_m = Eigen::Vector3d::Zero(), p1_m = Eigen::Vector3d::Zero();  // model frame
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();                            // unit, p0 -> p1
  double length_m = 0;
  Eigen::Matrix3d cov_p0_m2 = Eigen::Matrix3d::Identity(), cov_p1_m2 = Eigen::Matrix3d::Identity();
  int type = 0;  // features::LineType
  int support_px = 0;
  bool ignored = false;  // as ModelSurface
  std::string label;
};

struct LocalModel {
  // Unique in its map and stable for its life (edits, saves, exports); not
  // necessarily its index once local models were removed.
  int id = 0;
  std::string name;                  // the reference image's frame name ("frame-000057")
  Eigen::Isometry3d T_map_model = Eigen::Isometry3d::Identity();
  // The images fused into it: their frame names and poses in the model frame
  // (the first is the reference image, identity).
  std::vector<std::string> source_frames;
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> T_model_source;
  // The operator's annotations: free-text notes and tags; edited_utc is the
  // time of the last operator edit (ISO 8601, UTC; "" = as built).
  std::string notes;
  std::vector<std::string> tags;
  std::string edited_utc;
  // The direction of gravity in the model frame (unit), from a tilt sensor,
  // an IMU or the map's poses; zero: unknown (no orientation prior).
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  // Surfaces sorted by informativeness (most informative first); lines by length.
  std::vector<ModelSurface> surfaces;
  std::vector<ModelLine> lines;
  // Maps only: a small JPEG of the reference image, for the GUI (empty: none).
  std::vector<uint8_t> thumbnail_jpeg;
  // Queries only (not stored in maps): the image's depth thumbnail.
  DepthThumbnail depth;
};

struct Map {
  PinholeIntrinsics camera;          // the depth camera the local models were built with
  std::string descriptor;            // descriptor spec name of the surfaces' histograms ("" = none)
  std::string source;                // the recording it was built from (for messages)
  // The local models' poses come from ground truth / a trajectory. Without
  // them T_map_model is identity and only the local model is recognised
  // (no map pose, no place test across local models).
  bool poses_known = true;
  // Parameter values that differ from the registry's defaults when built.
  std::vector<std::pair<std::string, double>> params;
  std::vector<LocalModel> models;
  // The index of the local model with this id, or -1.
  int indexOf(int id) const {
    for (size_t i = 0; i < models.size(); ++i)
      if (models[i].id == id) return int(i);
    return -1;
  }
};

// Sorts `surfaces` by informativeness, computed as in the authors' code:
// with M = sum_j w_j n_j n_j^T over the surfaces (w_j = pixel count), surface
// i scores w_i / (n_i^T M n_i): a surface whose normal direction is rare
// ranks high, not merely a large one (a floor among many walls).
void rankSurfaces(std::vector<ModelSurface>* surfaces);

// Variance of a plane's position along its normal at point p (the plane's
// frame), J(p)^T C J(p) with J = (e1 . p, e2 . p, -1): e1, e2 are S_F's
// in-plane axes and C the (s1, s2, rho) covariance, as planes.cpp.
inline double planePositionVariance(const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, const Eigen::Matrix3d& C,
                                    const Eigen::Vector3d& p) {
  const Eigen::Vector3d J(e1.dot(p), e2.dot(p), -1.0);
  const double v = J.dot(C * J);
  return v > 0 ? v : 0;
}

// The point of a line nearest to p (on the infinite line).
inline Eigen::Vector3d nearestOnLine(const ModelLine& l, const Eigen::Vector3d& p) {
  return l.p0_m + l.direction * l.direction.dot(p - l.p0_m);
}

}  // namespace facet::recognition
