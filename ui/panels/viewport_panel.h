// The "3-D view" panel: the current frame's coloured point cloud, its camera
// frustum and axes, drawn with SceneRenderer into an OffscreenTarget the size
// of the panel and shown as an image. Left drag orbits (yaw / pitch), right
// or middle drag pans, the wheel zooms, double-click or "Reset view" goes
// back to the default framing.
//
// The scene is redrawn only when the frame, the view or the panel size
// changed: on llvmpipe a 100k-point draw costs ~20 ms, the rest of the UI ~3.
// Owns GL objects: destroy it before the context.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>

#include "render/offscreen_target.h"
#include "render/scene_renderer.h"
#include "render/view_camera.h"
#include "ui/studio_model.h"

namespace facet::ui {

class ViewportPanel {
 public:
  ViewportPanel();  // needs a current GL context
  ~ViewportPanel();
  void draw(StudioModel& model);
  void resetView(const StudioModel& model);

  // Where the 3-D image was shown in the last draw(), in display pixels
  // (top-left origin); empty before the first draw.
  cv::Rect imageRect_px() const { return image_rect_px_; }
  double lastSceneDrawMs() const { return scene_draw_ms_; }
  size_t scenesDrawn() const { return scenes_drawn_; }

 private:
  void handleMouse(float width_px, float height_px);
  void renderScene(int width_px, int height_px);

  std::unique_ptr<render::SceneRenderer> renderer_;
  std::unique_ptr<render::OffscreenTarget> target_;
  render::OrbitView view_;
  render::DrawStyle style_;
  uint64_t uploaded_frame_version_ = ~uint64_t(0);
  uint64_t view_recording_version_ = ~uint64_t(0);
  bool dirty_ = true;
  cv::Rect image_rect_px_;
  double scene_draw_ms_ = 0;
  size_t scenes_drawn_ = 0;
};

}  // namespace facet::ui
