// One-call offscreen rendering of a scene to an image, and the default view
// that frames one RGB-D frame together with its camera: used by
// `facet render`, the screenshot tests and the studio's thumbnails.
#pragma once

#include <opencv2/core.hpp>

#include "render/scene_geometry.h"
#include "render/scene_renderer.h"
#include "render/view_camera.h"

namespace facet::render {

// The view from above and behind a camera at T_world_camera, looking at the
// points' centre, far enough to show the camera frustum too. Camera frame
// conventions: y down, z forward, so "up" is -y of the camera.
OrbitView defaultFrameView(const SceneGeometry& geometry, const Eigen::Isometry3d& T_world_camera,
                           float yaw_deg = 35.f, float pitch_deg = 25.f, float distance_scale = 1.0f);

// Renders into a new OffscreenTarget of width x height and returns it as
// CV_8UC3 BGR. Needs a current GL context (any backend).
cv::Mat renderOffscreen(const SceneGeometry& geometry, const ViewCamera& camera, int width,
                        int height, const DrawStyle& style = {});

}  // namespace facet::render
