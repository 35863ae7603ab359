#include "core/synth/sensor.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include "core/synth/random.h"
#include "core/synth/texture.h"

namespace facet::synth {

namespace {

// Keys that separate the independent random streams of one frame.
enum Stream : uint64_t { kDisparity = 1, kGrazing, kEdgeDrop, kFlying, kFlyMix, kColorNoise };

float srgbEncodeExact(float linear) {
  linear = std::clamp(linear, 0.f, 1.f);
  return linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1.f / 2.4f) - 0.055f;
}

// sRGB encoding to 0..255 through a table (a pow per channel was 5 % of a frame).
class SrgbTable {
 public:
  SrgbTable() {
    for (int i = 0; i <= kSize; ++i) table_[i] = 255.f * srgbEncodeExact(float(i) / kSize);
  }
  float operator()(float linear) const {
    const float x = std::clamp(linear, 0.f, 1.f) * kSize;
    const int i = std::min(int(x), kSize - 1);
    return table_[i] + (x - i) * (table_[i + 1] - table_[i]);
  }

 private:
  static constexpr int kSize = 4096;
  float table_[kSize + 1];
};

struct Pass1 {  // per pixel, from the primary ray
  float z_m;    // true depth along the optical axis (0 = none / out of range)
  int surface;
  float cos_incidence;
  Eigen::Vector3f hit_w, normal_w;  // normal turned towards the camera
};

// Irradiance (linear RGB) at a point: ambient plus every light it sees.
// `occluder_hints` holds one triangle per light: the last occluder found,
// usually the one that shadows the neighbouring pixel too.
Eigen::Vector3f irradianceAt(const Scene& scene, const Bvh& bvh, const Eigen::Vector3f& hit_w,
                             const Eigen::Vector3f& n, bool shadows, int* occluder_hints) {
  Eigen::Vector3f irradiance = scene.ambient_rgb;
  const Eigen::Vector3f lift = hit_w + n * 2e-3f;  // avoid self-shadowing
  for (size_t li = 0; li < scene.lights.size(); ++li) {
    const Light& L = scene.lights[li];
    if (!L.on) continue;
    Eigen::Vector3f to_light;
    float dist, atten;
    if (L.kind == Light::kPoint) {
      if ((hit_w.array() < L.region_lo.array()).any() || (hit_w.array() > L.region_hi.array()).any()) continue;
      to_light = L.position_or_direction - hit_w;
      dist = to_light.norm();
      if (dist >= L.range_m) continue;
      to_light /= dist;
      // Inverse-square-like fall-off windowed to zero at the range.
      const float r = dist / L.range_m, w = 1.f - r * r;
      atten = w * w / (1.f + 9.f * r * r);
    } else {
      to_light = L.position_or_direction.normalized();
      dist = 1e3f;
      atten = 1.f;
    }
    const float lambert = n.dot(to_light);
    if (lambert <= 0) continue;
    if (shadows && bvh.occluded(lift, to_light, 1e-4f, dist - 1e-3f, &occluder_hints[li])) continue;
    irradiance += L.rgb * (lambert * atten);
  }
  return irradiance;
}

}  // namespace

SensorFrame renderSensorFrame(const Scene& scene, const Bvh& bvh, const Eigen::Isometry3f& T_wc,
                              const SensorModel& s, uint64_t key, int threads) {
  const int W = s.K.width, H = s.K.height;
  SensorFrame out;
  out.depth_raw.create(H, W, CV_16UC1);
  out.depth_true_m.create(H, W, CV_32FC1);
  out.color_bgr.create(H, W, CV_8UC3);
  out.labels.create(H, W, CV_32SC1);
  std::vector<Pass1> px(size_t(W) * H);

  const Eigen::Matrix3f R = T_wc.linear();
  const Eigen::Vector3f origin = T_wc.translation();
  const float fb = float(s.K.fx) * s.baseline_m;
  const float cos_start = std::cos(s.grazing_start_deg * float(M_PI / 180));
  const float cos_full = std::cos(s.grazing_full_deg * float(M_PI / 180));
  const float half_diag2 = float(0.25 * (double(W) * W + double(H) * H));
  static const SrgbTable srgb;
  // Colour noise sigma per 8-bit level: read noise plus shot noise.
  float sigma_of_level[257];
  for (int i = 0; i <= 256; ++i) sigma_of_level[i] = std::sqrt(s.read_noise * s.read_noise + s.shot_noise * s.shot_noise * float(i));

  auto rows = [&](auto&& fn) {
    // Rows are handed out one at a time, so a slower core simply takes
    // fewer; each row's result does not depend on which thread ran it.
    const int n = std::max(1, threads);
    std::atomic<int> next{0};
    auto work = [&] {
      for (int v; (v = next.fetch_add(1, std::memory_order_relaxed)) < H;) fn(v);
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < n; ++t) pool.emplace_back(work);
    work();
    for (auto& th : pool) th.join();
  };

  // Pass 1: primary rays: true depth, labels, hit points.
  rows([&](int v) {
    int hint = -1;  // the previous pixel's triangle
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector3f ray_c(float((u - s.K.cx) / s.K.fx), float((v - s.K.cy) / s.K.fy), 1.f);
      const float ray_len = ray_c.norm();
      const Eigen::Vector3f dir_w = R * (ray_c / ray_len);
      const Hit hit = bvh.intersect(origin, dir_w, 1e-4f, 1e30f, hint);
      hint = hit.triangle;
      Pass1& p = px[size_t(v) * W + u];
      if (hit.surface < 0) {
        p.z_m = 0.f, p.surface = -1, p.cos_incidence = 0.f;
        continue;
      }
      Eigen::Vector3f n = scene.surfaces[hit.surface].normal_world;
      float cos_inc = -n.dot(dir_w);
      if (cos_inc < 0) n = -n, cos_inc = -cos_inc;  // seen from its back side
      p.z_m = hit.t / ray_len;  // distance along the ray -> along the optical axis
      p.surface = hit.surface;
      p.cos_incidence = cos_inc;
      p.hit_w = origin + hit.t * dir_w;
      p.normal_w = n;
    }
  });

  // Irradiance on a half-resolution grid: lighting is smooth within a
  // surface, and the shadow rays are most of the cost. Pixels whose grid
  // neighbours show another surface get their own exact value below.
  const int GW = (W + 1) / 2, GH = (H + 1) / 2;
  std::vector<Eigen::Vector3f> grid(size_t(GW) * GH, Eigen::Vector3f::Zero());
  rows([&](int v) {
    if (v % 2) return;
    std::vector<int> hints(scene.lights.size(), -1);
    for (int u = 0; u < W; u += 2) {
      const Pass1& p = px[size_t(v) * W + u];
      if (p.surface >= 0) grid[size_t(v / 2) * GW + u / 2] = irradianceAt(scene, bvh, p.hit_w, p.normal_w, s.shadows, hints.data());
    }
  });

  // Colour: albedo x irradiance, exposure, vignetting, sRGB, sensor noise.
  rows([&](int v) {
    std::vector<int> hints(scene.lights.size(), -1);
    for (int u = 0; u < W; ++u) {
      const Pass1& p = px[size_t(v) * W + u];
      cv::Vec3b& bgr = out.color_bgr.at<cv::Vec3b>(v, u);
      if (p.surface < 0) {
        bgr = cv::Vec3b(0, 0, 0);
        continue;
      }
      Eigen::Vector3f irradiance;
      if (u % 2 == 0 && v % 2 == 0) {
        irradiance = grid[size_t(v / 2) * GW + u / 2];
      } else {
        // Bilinear over the grid samples around (u, v) on the same surface.
        const int gu = u / 2, gv = v / 2;
        const float fu = (u % 2) * 0.5f, fv = (v % 2) * 0.5f;
        Eigen::Vector3f acc = Eigen::Vector3f::Zero();
        float wsum = 0;
        for (int k = 0; k < 4; ++k) {
          const int du = k & 1, dv = k >> 1;
          const int su = 2 * (gu + du), sv = 2 * (gv + dv);
          if (su >= W || sv >= H || px[size_t(sv) * W + su].surface != p.surface) continue;
          const float w = (du ? fu : 1 - fu) * (dv ? fv : 1 - fv);
          if (w <= 0) continue;
          acc += w * grid[size_t(gv + dv) * GW + gu + du];
          wsum += w;
        }
        irradiance = wsum > 0.2f ? Eigen::Vector3f(acc / wsum) : irradianceAt(scene, bvh, p.hit_w, p.normal_w, s.shadows, hints.data());
      }
      const Surface& surf = scene.surfaces[p.surface];
      const Eigen::Vector3f a = albedo(scene.materials[surf.material], p.hit_w.dot(surf.tangent_u), p.hit_w.dot(surf.tangent_v));
      const float du = float(u - s.K.cx), dv = float(v - s.K.cy);
      const float vig = 1.f - s.vignetting * (du * du + dv * dv) / half_diag2;
      const Eigen::Vector3f c = a.cwiseProduct(irradiance) * (s.exposure * vig);
      const uint64_t pixel_key = hash(key, kColorNoise, uint64_t(v) * W + u) * 4;
      for (int k = 0; k < 3; ++k) {
        float val = srgb(c[2 - k]);  // BGR order
        if (s.noise) {
          const float sigma = sigma_of_level[std::clamp(int(val), 0, 256)];
          val += sigma * gaussianFast(mix64(pixel_key + uint64_t(k)));
        }
        bgr[k] = uint8_t(std::clamp(val, 0.f, 255.f) + 0.5f);
      }
    }
  });

  // Pass 2: range limits, labels, noise, edges.
  rows([&](int v) {
    for (int u = 0; u < W; ++u) {
      const size_t i = size_t(v) * W + u;
      const Pass1& p = px[i];
      const bool in_range = p.surface >= 0 && p.z_m >= s.min_depth_m && p.z_m <= s.max_depth_m;
      out.labels.at<int32_t>(v, u) = p.surface;
      out.depth_true_m.at<float>(v, u) = in_range ? p.z_m : 0.f;
      uint16_t& raw = out.depth_raw.at<uint16_t>(v, u);
      if (!in_range) {
        raw = 0;
        continue;
      }
      float z = p.z_m;
      if (s.noise) {
        const uint64_t pix = i;
        // Grazing-angle dropout.
        if (p.cos_incidence < cos_start) {
          const float t = std::clamp((cos_start - p.cos_incidence) / (cos_start - cos_full), 0.f, 1.f);
          if (uniform01f(hash(key, kGrazing, pix)) < t) {
            raw = 0;
            continue;
          }
        }
        // Depth edge: a 4-neighbour much farther or without a reading.
        float far_z = 0;
        bool edge = false;
        const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
        for (int k = 0; k < 4; ++k) {
          const int uu = u + du[k], vv = v + dv[k];
          if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
          const Pass1& q = px[size_t(vv) * W + uu];
          const float qz = q.surface >= 0 ? q.z_m : 1e3f;
          if (qz > z + s.edge_jump_m + 0.02f * z) edge = true, far_z = std::max(far_z, std::min(qz, s.max_depth_m));
        }
        if (edge) {
          if (uniform01f(hash(key, kEdgeDrop, pix)) < s.edge_dropout) {
            raw = 0;
            continue;
          }
          if (uniform01f(hash(key, kFlying, pix)) < s.flying_pixel) {
            const float t = 0.15f + 0.7f * uniform01f(hash(key, kFlyMix, pix));
            z = z + t * (far_z - z);
          }
        }
        // Disparity noise and quantisation.
        float disparity = fb / z + s.disparity_sigma_px * gaussianFast(hash(key, kDisparity, pix));
        if (s.disparity_step_px > 0) disparity = std::round(disparity / s.disparity_step_px) * s.disparity_step_px;
        if (disparity <= 0) {
          raw = 0;
          continue;
        }
        z = fb / disparity;
        if (z < s.min_depth_m || z > s.max_depth_m) {
          raw = 0;
          continue;
        }
      }
      raw = uint16_t(std::min(65534L, std::lround(z * s.depth_units_per_m)));
    }
  });

  // Visible planes in the camera frame.
  std::vector<int> count(scene.surfaces.size(), 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const int id = out.labels.at<int32_t>(v, u);
      if (id >= 0 && out.depth_true_m.at<float>(v, u) > 0) ++count[id];
    }
  const Eigen::Matrix3f Rt = R.transpose();
  for (size_t id = 0; id < count.size(); ++id) {
    if (!count[id]) continue;
    const Surface& surf = scene.surfaces[id];
    VisiblePlane vp;
    vp.surface = int(id);
    vp.normal_camera = Rt * surf.normal_world;
    vp.offset_m = surf.offset_m - surf.normal_world.dot(origin);
    if (vp.offset_m > 0) vp.normal_camera = -vp.normal_camera, vp.offset_m = -vp.offset_m;  // face the camera
    vp.pixels = count[id];
    out.planes.push_back(vp);
  }
  return out;
}

}  // namespace facet::synth
