// The "Frame" panel: the current frame's colour image and its colourised
// depth (TURBO, 0.5-5 m, no reading = black) side by side, what is known
// about the frame (name, timestamp, valid depth, ground-truth pose), and the
// transport: first / previous / play / next / last and a frame slider.
// The "Features" toggle under the colour image (StudioView::frame_features) shows the frame's plane
// segments and lines on it instead (FeatureOverlay, recomputed when the
// frame or the settings change), with their counts and extraction time.
// Owns the GL textures of the two images: destroy it before the context.
#pragma once

#include <cstdint>
#include <memory>

#include "render/texture.h"
#include "ui/frame_images.h"
#include "ui/studio_model.h"

namespace facet::ui {

class FramePanel {
 public:
  FramePanel();
  ~FramePanel();
  void draw(StudioModel& model);
  const FeatureOverlay& overlay() const { return overlay_; }

 private:
  void uploadIfChanged(const StudioModel& model);

  DepthColormap colormap_;
  std::unique_ptr<render::Texture2D> color_tex_, depth_tex_, legend_tex_, overlay_tex_;
  FeatureOverlay overlay_;
  uint64_t overlay_uploaded_ = ~uint64_t(0);
  uint64_t uploaded_version_ = ~uint64_t(0);
  bool has_color_ = false, has_depth_ = false;
};

}  // namespace facet::ui
