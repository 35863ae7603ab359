#include "core/recognition/model_builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/descriptors/descriptor_spec.h"

namespace facet::recognition {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

bool noDescriptor(const std::string& d) { return d.empty() || d == "none"; }

// Pools two normalised sparse histograms, weighted by their pixel counts.
descriptors::Histogram poolHistograms(const descriptors::Histogram& a, double wa, const descriptors::Histogram& b,
                                      double wb) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  descriptors::Histogram out;
  const double s = wa + wb;
  const float fa = float(wa / s), fb = float(wb / s);
  size_t i = 0, j = 0;
  while (i < a.cells.size() || j < b.cells.size()) {
    if (j == b.cells.size() || (i < a.cells.size() && a.cells[i] < b.cells[j])) {
      out.cells.push_back(a.cells[i]), out.weights.push_back(fa * a.weights[i]), ++i;
    } else if (i == a.cells.size() || b.cells[j] < a.cells[i]) {
      out.cells.push_back(b.cells[j]), out.weights.push_back(fb * b.weights[j]), ++j;
    } else {
      out.cells.push_back(a.cells[i]), out.weights.push_back(fa * a.weights[i] + fb * b.weights[j]), ++i, ++j;
    }
  }
  out.samples = a.samples + b.samples;
  return out;
}

double positionVariance(const ModelSurface& s, const Eigen::Vector3d& p) {
  return planePositionVariance(s.R_model_surface.col(0), s.R_model_surface.col(1), s.cov_s1_s2_rho, p);
}

FrameProcessorOptions withOutlines(FrameProcessorOptions o) {
  o.features.outlines = o.map_extras;
  return o;
}

}  // namespace

FrameProcessorOptions frameProcessorOptionsFromParams(const ParamSet& params, const std::string& descriptor) {
  FrameProcessorOptions o;
  o.features = features::featureOptionsFromParams(params);
  o.features.outlines = false;
  o.features.threads = 1;
  o.describer = descriptors::describerOptionsFromParams(params);
  o.descriptor = descriptor;
  o.max_surfaces = params.getInt("recognition.model_surfaces");
  o.max_lines = params.getInt("recognition.model_lines");
  if (!noDescriptor(descriptor)) (void)descriptors::parseDescriptor(descriptor);  // throws on a bad name
  return o;
}

FrameProcessor::FrameProcessor(const RgbdCalibration& calib, const FrameProcessorOptions& options)
    : opt_(withOutlines(options)), back_(calib), extractor_(calib.depth, opt_.features) {
  if (!noDescriptor(opt_.descriptor))
    describer_ = std::make_unique<descriptors::SurfaceDescriber>(
        std::vector<descriptors::DescriptorSpec>{descriptors::parseDescriptor(opt_.descriptor)}, opt_.describer);
}

LocalModel FrameProcessor::process(const Frame& frame, ProcessingTimes* times) {
  ProcessingTimes t;
  auto t0 = std::chrono::steady_clock::now();
  back_.run(frame.depth_raw, &cloud_);
  t.back_projection_ms = msSince(t0);
  extractor_.run(cloud_, frame.color_registered, &feats_);
  t.planes_ms = feats_.planes_ms;
  t.lines_ms = feats_.lines_ms;
  const descriptors::FrameDescriptors* d = nullptr;
  if (describer_ && !frame.color_registered.empty()) {
    t0 = std::chrono::steady_clock::now();
    describer_->run(feats_.planes.labels, int(feats_.planes.segments.size()), frame.color_registered,
                    frame.color_valid, &descs_);
    t.descriptors_ms = msSince(t0);
    d = &descs_;
  }
  t0 = std::chrono::steady_clock::now();
  LocalModel m = makeLocalModel(feats_, d, cloud_, opt_.max_surfaces, opt_.max_lines, &extent_,
                                opt_.map_extras && !frame.color_registered.empty() ? &frame.color_registered : nullptr);
  if (opt_.map_extras) m.thumbnail_jpeg = makeThumbnailJpeg(frame.color_bgr.empty() ? frame.color_registered : frame.color_bgr,
                                                            opt_.thumbnail_width_px);
  if (opt_.depth_thumbnail) makeDepthThumbnail(cloud_, back_.calibration().depth, 8, &m.depth);
  m.name = frame.info.name;
  m.source_frames = {frame.info.name};
  m.T_model_source = {Eigen::Isometry3d::Identity()};
  t.model_ms = msSince(t0);
  if (times) *times = t;
  return m;
}

void makeDepthThumbnail(const OrganizedCloud& cloud, const PinholeIntrinsics& K, int block_px, DepthThumbnail* out) {
  out->block_px = block_px;
  out->width = cloud.width / block_px, out->height = cloud.height / block_px;
  out->fx = K.fx / block_px, out->fy = K.fy / block_px;
  // Block (i, j) covers pixels [i b, (i + 1) b): its centre (i + 0.5) b - 0.5.
  out->cx = (K.cx + 0.5) / block_px - 0.5, out->cy = (K.cy + 0.5) / block_px - 0.5;
  out->min_depth_m.assign(size_t(out->width) * out->height, 0.f);
  for (int v = 0; v < out->height * block_px; ++v) {
    float* row = &out->min_depth_m[size_t(v / block_px) * out->width];
    const float* p = cloud.at(0, v);
    for (int u = 0; u < out->width * block_px; ++u, p += 3) {
      const float z = p[2];
      if (!(z > 0)) continue;
      float& m = row[u / block_px];
      if (m == 0.f || z < m) m = z;
    }
  }
}

LocalModel makeLocalModel(const features::FrameFeatures& feats, const descriptors::FrameDescriptors* descs,
                          const OrganizedCloud& cloud, int max_surfaces, int max_lines,
                          std::vector<double>* scratch, const cv::Mat* color_bgr) {
  const auto& segs = feats.planes.segments;
  const int n = int(segs.size());
  std::vector<double> local;
  std::vector<double>& ext = scratch ? *scratch : local;
  const double inf = std::numeric_limits<double>::infinity();
  ext.assign(4 * size_t(n), 0.0);
  for (int s = 0; s < n; ++s) ext[4 * s] = ext[4 * s + 2] = inf, ext[4 * s + 1] = ext[4 * s + 3] = -inf;
  // In-plane extents from every 2nd pixel of every 2nd row: the extent is
  // used with a margin, so a pixel of resolution is plenty.
  const cv::Mat& labels = feats.planes.labels;
  if (!labels.empty() && labels.cols == cloud.width && labels.rows == cloud.height) {
    for (int v = 0; v < labels.rows; v += 2) {
      const int* row = labels.ptr<int>(v);
      for (int u = 0; u < labels.cols; u += 2) {
        const int s = row[u];
        if (s < 0 || s >= n) continue;
        const float* p = cloud.at(u, v);
        const Eigen::Vector3d d(p[0] - segs[s].centroid_camera_m.x(), p[1] - segs[s].centroid_camera_m.y(),
                                p[2] - segs[s].centroid_camera_m.z());
        const double x = segs[s].R_camera_segment.col(0).dot(d), y = segs[s].R_camera_segment.col(1).dot(d);
        double* e = &ext[4 * size_t(s)];
        e[0] = std::min(e[0], x), e[1] = std::max(e[1], x), e[2] = std::min(e[2], y), e[3] = std::max(e[3], y);
      }
    }
  }
  // Free-space samples: pixels of an 8 px grid, at most kSamples per
  // segment evenly over its grid pixels, moved onto the segment's plane.
  constexpr int kGrid = 8, kSamples = 16;
  std::vector<int> grid_count(size_t(n), 0), taken(size_t(n), 0), seen(size_t(n), 0);
  std::vector<std::vector<Eigen::Vector3f>> samples(static_cast<size_t>(n));
  if (!labels.empty() && labels.cols == cloud.width && labels.rows == cloud.height) {
    for (int pass = 0; pass < 2; ++pass)
      for (int v = kGrid / 2; v < labels.rows; v += kGrid) {
        const int* row = labels.ptr<int>(v);
        for (int u = kGrid / 2; u < labels.cols; u += kGrid) {
          const int s = row[u];
          if (s < 0 || s >= n) continue;
          if (pass == 0) {
            ++grid_count[size_t(s)];
            continue;
          }
          const int stride = std::max(1, (grid_count[size_t(s)] + kSamples - 1) / kSamples);
          if (seen[size_t(s)]++ % stride != 0 || taken[size_t(s)] >= kSamples) continue;
          const float* p = cloud.at(u, v);
          if (!std::isfinite(p[2])) continue;
          const Eigen::Vector3d q(p[0], p[1], p[2]);
          const Eigen::Vector3d on = q - (segs[s].n_camera.dot(q) - segs[s].rho_m) * segs[s].n_camera;
          samples[size_t(s)].push_back(on.cast<float>());
          ++taken[size_t(s)];
        }
      }
  }
  // Mean colours (maps only), from every 2nd pixel of every 2nd row.
  std::vector<Eigen::Vector4d> rgb_sum;
  if (color_bgr && color_bgr->type() == CV_8UC3 && !labels.empty() && color_bgr->size() == labels.size()) {
    rgb_sum.assign(size_t(n), Eigen::Vector4d::Zero());
    for (int v = 0; v < labels.rows; v += 2) {
      const int* row = labels.ptr<int>(v);
      const cv::Vec3b* c = color_bgr->ptr<cv::Vec3b>(v);
      for (int u = 0; u < labels.cols; u += 2) {
        const int s = row[u];
        if (s < 0 || s >= n) continue;
        rgb_sum[size_t(s)] += Eigen::Vector4d(c[u][2], c[u][1], c[u][0], 1);
      }
    }
  }
  const bool with_outlines = feats.outlines.size() == size_t(n);
  LocalModel m;
  m.surfaces.reserve(n);
  for (int s = 0; s < n; ++s) {
    const auto& g = segs[s];
    ModelSurface ms;
    ms.n = g.n_camera;
    ms.rho_m = g.rho_m;
    ms.centroid_m = g.centroid_camera_m;
    ms.R_model_surface = g.R_camera_segment;
    ms.cov_s1_s2_rho = g.cov_s1_s2_rho;
    const double* e = &ext[4 * size_t(s)];
    ms.extent_m = e[0] <= e[1] ? Eigen::Vector4d(e[0], e[1], e[2], e[3]) : Eigen::Vector4d::Zero();
    ms.pixel_count = g.pixel_count;
    ms.area_m2 = g.area_m2;
    if (descs && !descs->histograms.empty() && s < int(descs->histograms[0].size()))
      ms.descriptor = descs->histograms[0][s];
    ms.samples_m = std::move(samples[size_t(s)]);
    if (with_outlines) {
      ms.outline_m = feats.outlines[size_t(s)].vertices_camera_m;
      ms.outline_triangles = feats.outlines[size_t(s)].triangles;
    }
    if (!rgb_sum.empty() && rgb_sum[size_t(s)][3] > 0)
      ms.mean_rgb = (rgb_sum[size_t(s)].head<3>() / (255.0 * rgb_sum[size_t(s)][3])).cast<float>();
    if (!ms.n.allFinite() || !ms.cov_s1_s2_rho.allFinite()) continue;
    m.surfaces.push_back(std::move(ms));
  }
  rankSurfaces(&m.surfaces);
  if (int(m.surfaces.size()) > max_surfaces) m.surfaces.resize(max_surfaces);
  for (const auto& l : feats.lines.lines) {  // longest first
    if (int(m.lines.size()) >= max_lines) break;
    ModelLine ml;
    ml.p0_m = l.p0_camera_m, ml.p1_m = l.p1_camera_m, ml.direction = l.direction_camera;
    ml.length_m = l.length_m, ml.cov_p0_m2 = l.cov_p0_m2, ml.cov_p1_m2 = l.cov_p1_m2;
    ml.type = int(l.type), ml.support_px = l.support_px;
    if (ml.p0_m.allFinite() && ml.p1_m.allFinite() && ml.length_m > 0) m.lines.push_back(ml);
  }
  return m;
}

void rankSurfaces(std::vector<ModelSurface>* surfaces) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (const auto& s : *surfaces) M += double(s.pixel_count) * s.n * s.n.transpose();
  for (auto& s : *surfaces) {
    const double d = s.n.dot(M * s.n);
    s.informativeness = d > 0 ? s.pixel_count / d : 0;
  }
  std::stable_sort(surfaces->begin(), surfaces->end(),
                   [](const ModelSurface& a, const ModelSurface& b) { return a.informativeness > b.informativeness; });
}

ModelSurface transformSurface(const ModelSurface& s, const Eigen::Isometry3d& T_b_a) {
  ModelSurface o = s;
  const Eigen::Matrix3d R = T_b_a.linear();
  o.n = R * s.n;
  o.centroid_m = T_b_a * s.centroid_m;
  o.rho_m = o.n.dot(o.centroid_m);
  o.R_model_surface = R * s.R_model_surface;
  // rho is the offset at the frame's origin: moving the origin by -t couples
  // it to the normal's tilt, rho_b = rho_a + s1 (e1 . t) + s2 (e2 . t).
  const Eigen::Vector3d t = T_b_a.translation();
  Eigen::Matrix3d B = Eigen::Matrix3d::Identity();
  B(2, 0) = o.R_model_surface.col(0).dot(t);
  B(2, 1) = o.R_model_surface.col(1).dot(t);
  o.cov_s1_s2_rho = B * s.cov_s1_s2_rho * B.transpose();
  const Eigen::Isometry3f Tf = T_b_a.cast<float>();
  for (auto& p : o.samples_m) p = Tf * p;
  for (auto& p : o.outline_m) p = Tf * p;
  return o;
}

ModelLine transformLine(const ModelLine& l, const Eigen::Isometry3d& T_b_a) {
  ModelLine o = l;
  const Eigen::Matrix3d R = T_b_a.linear();
  o.p0_m = T_b_a * l.p0_m, o.p1_m = T_b_a * l.p1_m, o.direction = R * l.direction;
  o.cov_p0_m2 = R * l.cov_p0_m2 * R.transpose();
  o.cov_p1_m2 = R * l.cov_p1_m2 * R.transpose();
  return o;
}

LocalModel fuseLocalModels(const std::vector<LocalModel>& parts,
                           const std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>& T_first_part,
                           int max_surfaces, int max_lines) {
  LocalModel out;
  if (parts.empty()) return out;
  out.name = parts[0].name;
  out.T_map_model = parts[0].T_map_model;
  out.notes = parts[0].notes;
  out.tags = parts[0].tags;
  out.thumbnail_jpeg = parts[0].thumbnail_jpeg;
  const double kAngleFloor = 2.0 * M_PI / 180, kOffsetFloor = 0.02, kTouch = 0.10;
  for (size_t k = 0; k < parts.size(); ++k) {
    const Eigen::Isometry3d T = k < T_first_part.size() ? T_first_part[k] : Eigen::Isometry3d::Identity();
    for (size_t f = 0; f < parts[k].source_frames.size(); ++f) {
      out.source_frames.push_back(parts[k].source_frames[f]);
      out.T_model_source.push_back(T * (f < parts[k].T_model_source.size() ? parts[k].T_model_source[f]
                                                                              : Eigen::Isometry3d::Identity()));
    }
    for (const auto& s0 : parts[k].surfaces) {
      ModelSurface s = transformSurface(s0, T);
      bool merged = false;
      for (auto& o : out.surfaces) {
        const double angle = std::acos(std::clamp(s.n.dot(o.n), -1.0, 1.0));
        const double sa = std::sqrt(s.cov_s1_s2_rho(0, 0) + s.cov_s1_s2_rho(1, 1) + o.cov_s1_s2_rho(0, 0) +
                                    o.cov_s1_s2_rho(1, 1));
        if (angle > 3 * sa + kAngleFloor) continue;
        const double e = o.n.dot(s.centroid_m) - o.rho_m;
        const double ve = positionVariance(o, s.centroid_m) + positionVariance(s, s.centroid_m);
        if (std::abs(e) > 3 * std::sqrt(ve) + kOffsetFloor) continue;
        // Overlap in o's plane: s's extent box corners projected into o's frame.
        const Eigen::Vector3d d = s.centroid_m - o.centroid_m;
        double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
        for (int c = 0; c < 4; ++c) {
          const Eigen::Vector3d corner = d + s.R_model_surface.col(0) * s.extent_m[c & 1 ? 1 : 0] +
                                         s.R_model_surface.col(1) * s.extent_m[c & 2 ? 3 : 2];
          const double x = o.R_model_surface.col(0).dot(corner), y = o.R_model_surface.col(1).dot(corner);
          x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        }
        if (x0 > o.extent_m[1] + kTouch || x1 < o.extent_m[0] - kTouch || y0 > o.extent_m[3] + kTouch ||
            y1 < o.extent_m[2] - kTouch)
          continue;
        o.extent_m = Eigen::Vector4d(std::min(o.extent_m[0], x0), std::max(o.extent_m[1], x1),
                                     std::min(o.extent_m[2], y0), std::max(o.extent_m[3], y1));
        o.descriptor = poolHistograms(o.descriptor, o.pixel_count, s.descriptor, s.pixel_count);
        o.samples_m.insert(o.samples_m.end(), s.samples_m.begin(), s.samples_m.end());
        // Both outlines are kept (drawn as one mesh; they overlap where the views did).
        const uint32_t base = uint32_t(o.outline_m.size());
        o.outline_m.insert(o.outline_m.end(), s.outline_m.begin(), s.outline_m.end());
        for (uint32_t t : s.outline_triangles) o.outline_triangles.push_back(base + t);
        const double wo = o.pixel_count, ws = s.pixel_count;
        if (wo + ws > 0 && !s.mean_rgb.isZero())
          o.mean_rgb = o.mean_rgb.isZero() ? s.mean_rgb : ((wo * o.mean_rgb.cast<double>() + ws * s.mean_rgb.cast<double>()) / (wo + ws)).cast<float>();
        o.ignored = o.ignored || s.ignored;
        // The plane of the better-supported view (its covariance is its own);
        // the union's extent about the kept centroid.
        if (s.pixel_count > o.pixel_count) {
          const Eigen::Vector4d ext_in_o = o.extent_m;
          const Eigen::Vector3d shift = o.centroid_m - s.centroid_m;
          ModelSurface keep = s;
          keep.descriptor = o.descriptor;
          keep.samples_m = o.samples_m;
          keep.outline_m = o.outline_m;
          keep.outline_triangles = o.outline_triangles;
          keep.mean_rgb = o.mean_rgb;
          keep.ignored = o.ignored;
          keep.label = o.label.empty() ? s.label : o.label;
          // Re-express the union box in s's axes (conservatively, via its corners).
          double a0 = std::numeric_limits<double>::infinity(), a1 = -a0, b0 = a0, b1 = -a0;
          for (int c = 0; c < 4; ++c) {
            const Eigen::Vector3d corner = shift + o.R_model_surface.col(0) * ext_in_o[c & 1 ? 1 : 0] +
                                           o.R_model_surface.col(1) * ext_in_o[c & 2 ? 3 : 2];
            const double x = s.R_model_surface.col(0).dot(corner), y = s.R_model_surface.col(1).dot(corner);
            a0 = std::min(a0, x), a1 = std::max(a1, x), b0 = std::min(b0, y), b1 = std::max(b1, y);
          }
          keep.extent_m = Eigen::Vector4d(a0, a1, b0, b1);
          keep.pixel_count = s.pixel_count + o.pixel_count;
          keep.area_m2 = s.area_m2 + o.area_m2;
          o = keep;
        } else {
          o.pixel_count += s.pixel_count;
          o.area_m2 += s.area_m2;
        }
        merged = true;
        break;
      }
      if (!merged) out.surfaces.push_back(s);
    }
    for (const auto& l0 : parts[k].lines) {
      const ModelLine l = transformLine(l0, T);
      bool dup = false;
      for (const auto& o : out.lines) {
        if (std::abs(l.direction.dot(o.direction)) < std::cos(3.0 * M_PI / 180)) continue;
        const Eigen::Vector3d mid = 0.5 * (l.p0_m + l.p1_m);
        if ((nearestOnLine(o, mid) - mid).norm() > 0.03) continue;
        const double s = o.direction.dot(mid - o.p0_m);
        if (s < -0.05 || s > o.length_m + 0.05) continue;
        dup = true;
        break;
      }
      if (!dup) out.lines.push_back(l);
    }
  }
  rankSurfaces(&out.surfaces);
  if (int(out.surfaces.size()) > max_surfaces) out.surfaces.resize(max_surfaces);
  std::stable_sort(out.lines.begin(), out.lines.end(),
                   [](const ModelLine& a, const ModelLine& b) { return a.length_m > b.length_m; });
  if (int(out.lines.size()) > max_lines) out.lines.resize(max_lines);
  return out;
}

std::vector<uint8_t> makeThumbnailJpeg(const cv::Mat& color_bgr, int width_px) {
  std::vector<uint8_t> jpeg;
  if (color_bgr.empty() || width_px <= 0) return jpeg;
  cv::Mat small;
  const int h = std::max(1, int(std::lround(double(color_bgr.rows) * width_px / color_bgr.cols)));
  cv::resize(color_bgr, small, cv::Size(width_px, h), 0, 0, cv::INTER_AREA);
  cv::imencode(".jpg", small, jpeg, {cv::IMWRITE_JPEG_QUALITY, 80});
  return jpeg;
}

}  // namespace facet::recognition
