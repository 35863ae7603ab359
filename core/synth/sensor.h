// A Kinect-like RGB-D sensor rendered by ray casting a synth::Scene.
//
// Depth noise follows the structured-light model: disparity D = f b / z gets
// Gaussian noise sigma_d and is quantised to 1/8 px, so sigma_z ~ z^2 sigma_d
// / (f b); readings drop out at grazing angles and next to depth edges, some
// edge pixels "fly" between foreground and background, and nothing outside
// [min_depth_m, max_depth_m] is returned. Colour is Lambertian shading under
// ambient, point and directional lights with shadows, exposure, vignetting,
// sRGB encoding and shot + read noise.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "core/camera.h"
#include "core/synth/bvh.h"
#include "core/synth/scene.h"

namespace facet::synth {

struct SensorModel {
  PinholeIntrinsics K;  // depth and colour share it (registered)
  float min_depth_m = 0.5f;
  float max_depth_m = 5.0f;
  float baseline_m = 0.075f;
  // 0.06 px gives sigma_z = 1.4 mm * z^2 (z in m), Khoshelham & Elberink's Kinect figure.
  float disparity_sigma_px = 0.06f;
  float disparity_step_px = 0.125f;
  float grazing_start_deg = 79.f;  // dropout probability ramps from 0 here ...
  float grazing_full_deg = 88.f;   // ... to 1 here (angle between ray and normal)
  float edge_jump_m = 0.04f;       // a neighbour this much farther marks a depth edge (plus 2 % of z)
  float edge_dropout = 0.45f;      // probability an edge pixel is lost
  float flying_pixel = 0.25f;      // probability a kept edge pixel mixes both depths
  bool noise = true;               // false: exact depth and colour (for ground-truth checks)
  // Colour.
  float exposure = 1.0f;
  float vignetting = 0.3f;   // relative fall-off at the image corner
  float read_noise = 1.5f;   // 8-bit units
  float shot_noise = 0.35f;  // 8-bit units per sqrt(8-bit unit)
  bool shadows = true;
  int depth_units_per_m = 5000;  // TUM convention
};

struct VisiblePlane {
  int surface = -1;
  Eigen::Vector3f normal_camera;  // unit, pointing towards the camera side
  float offset_m = 0;             // n . p = offset in the camera frame
  int pixels = 0;
};

struct SensorFrame {
  cv::Mat depth_raw;     // CV_16UC1, depth_units_per_m, 0 = invalid
  cv::Mat depth_true_m;  // CV_32FC1 noise-free depth along z, 0 where nothing is hit / out of range
  cv::Mat color_bgr;     // CV_8UC3
  cv::Mat labels;        // CV_32SC1 surface id seen at each pixel, -1 none
  std::vector<VisiblePlane> planes;  // surfaces with pixels, by surface id
};

// Renders the view of a camera at T_world_camera (camera: x right, y down,
// z forward). `noise_key` selects the noise realisation; the same inputs
// give bit-identical output for any `threads`.
SensorFrame renderSensorFrame(const Scene& scene, const Bvh& bvh, const Eigen::Isometry3f& T_world_camera,
                              const SensorModel& sensor, uint64_t noise_key, int threads = 2);

}  // namespace facet::synth
