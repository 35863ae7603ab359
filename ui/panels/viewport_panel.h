// The "3-D view" panel, drawn with SceneRenderer into an OffscreenTarget the
// size of the panel and shown as an image. Three modes (StudioView::scene):
//   Frame       the current frame's coloured point cloud, its camera frustum
//               and axes, in the camera frame;
//   Map         the whole open map in the map frame: every local model's
//               surfaces (coloured by segment, normal or descriptor), lines
//               and camera frustum, plus the current frame's cloud at its
//               ground-truth pose when the recording has one;
//   Hypothesis  the localisation debugger's selected hypothesis
//               (StudioView::scene.hypothesis): model and moved query features and their
//               correspondences, in the model frame.
// Left drag orbits, right or middle drag pans, the wheel zooms, double-click
// or "Reset view" frames everything. A click without a drag picks the
// feature under the mouse (Map, Hypothesis): it is highlighted, its local
// model selected in the map editor, and FeatureInspector shows it.
//
// The scene is redrawn only when something it shows, the view or the panel
// size changed; the geometry is rebuilt and uploaded only when the map, the
// options, the selection or the hypothesis changed. While orbiting it is
// redrawn every frame: with the 7-Scenes map (15 local models, 17k
// triangles after decimation) a whole studio frame takes ~15 ms on
// llvmpipe, ~30 ms with the frame cloud shown (bench/studio_view_bench.cpp).
// Owns GL objects: destroy it before the context.
#pragma once

#include <imgui.h>

#include <cstdint>
#include <memory>
#include <string>
#include <opencv2/core.hpp>

#include "render/offscreen_target.h"
#include "render/scene_renderer.h"
#include "render/view_camera.h"
#include "ui/map_scene.h"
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
  // The last built Map / Hypothesis scene (tests, benchmarks).
  const render::SceneGeometry& sceneGeometry() const { return scene_; }

 private:
  void drawToolbar(StudioModel& model);
  void handleMouse(StudioModel& model, float width_px, float height_px);
  void pickAt(StudioModel& model, float x_px, float y_px, int width_px, int height_px);
  void updateScene(StudioModel& model);
  void renderScene(const StudioModel& model, int width_px, int height_px);
  void drawInspector(StudioModel& model, const ImVec2& p0, const ImVec2& p1);

  std::unique_ptr<render::SceneRenderer> frame_renderer_;  // Frame mode: the camera-frame cloud
  std::unique_ptr<render::SceneRenderer> scene_renderer_;  // Map / Hypothesis geometry
  std::unique_ptr<render::SceneRenderer> cloud_renderer_;  // Map mode: the frame's cloud at its pose
  std::unique_ptr<render::OffscreenTarget> target_;
  render::OrbitView view_;
  render::DrawStyle style_;
  SceneMode framed_mode_ = SceneMode::Frame;  // the mode view_ was framed for
  uint64_t uploaded_frame_version_ = ~uint64_t(0);
  uint64_t view_recording_version_ = ~uint64_t(0);
  // What the uploaded Map / Hypothesis scene was built from.
  struct SceneKey {
    SceneMode mode = SceneMode::Frame;
    uint64_t map_version = ~uint64_t(0), hypothesis_version = ~uint64_t(0);
    MapSceneOptions options;
    bool operator==(const SceneKey& o) const;
  } scene_key_;
  std::string scene_map_path_;  // the map file the scene was built from
  bool scene_framed_ = false;  // Map / Hypothesis: framed once after the first build
  uint64_t cloud_frame_version_ = ~uint64_t(0);
  bool cloud_shown_ = false;  // the frame cloud is part of the Map scene now
  // scene_: the map or hypothesis scene (as built); cloud_: the frame's
  // cloud at its pose (map frame).
  render::SceneGeometry scene_, cloud_;
  bool scene_uploaded_ = false;
  ScenePickIndex pick_index_;
  HypothesisView hypothesis_;  // model.view().scene.hypothesis, read each frame
  bool had_map_ = false;
  bool press_inside_ = false;
  ImVec2 press_pos_{0, 0};
  bool dirty_ = true;
  cv::Rect image_rect_px_;
  double scene_draw_ms_ = 0;
  size_t scenes_drawn_ = 0;
};

}  // namespace facet::ui
