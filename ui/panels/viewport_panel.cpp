#include "ui/panels/viewport_panel.h"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "render/gl.h"
#include "render/snapshot.h"
#include "ui/panels/feature_inspector.h"
#include "ui/panels/widgets.h"

namespace facet::ui {

namespace {
constexpr float kOrbitRadPerPx = 0.008f;
constexpr float kZoomPerWheelStep = 0.88f;
constexpr float kFovY_rad = 0.9f;
constexpr float kClickSlop_px = 4.f;   // a press and release closer than this is a click, not a drag
constexpr float kPickTolerance_px = 6.f;
constexpr size_t kMapCloudPoints = 35000;
constexpr float kSpinRadPerFrame = 0.01f;  // turntable: a turn in ~10 s at 60 frames/s
constexpr float kInspectorWidth_px = 330.f;

const char* modeName(SceneMode m) {
  switch (m) {
    case SceneMode::Frame: return "Frame";
    case SceneMode::Map: return "Map";
    case SceneMode::Hypothesis: return "Hypothesis";
  }
  return "?";
}

bool sameOptions(const MapSceneOptions& a, const MapSceneOptions& b) {
  return a.color_by == b.color_by && a.surfaces == b.surfaces && a.lines == b.lines && a.frusta == b.frusta &&
         a.edges == b.edges && a.selected_model_id == b.selected_model_id && a.picked == b.picked &&
         a.frustum_depth_m == b.frustum_depth_m;
}
}  // namespace

bool ViewportPanel::SceneKey::operator==(const SceneKey& o) const {
  return mode == o.mode && map_version == o.map_version && hypothesis_version == o.hypothesis_version &&
         sameOptions(options, o.options);
}

ViewportPanel::ViewportPanel()
    : frame_renderer_(std::make_unique<render::SceneRenderer>()),
      scene_renderer_(std::make_unique<render::SceneRenderer>()),
      cloud_renderer_(std::make_unique<render::SceneRenderer>()),
      target_(std::make_unique<render::OffscreenTarget>(64, 64)) {
  // The cloud is drawn at a pixel stride of 2 (see StudioModelOptions): 3 px
  // points close the gaps between neighbours at the default framing.
  style_.point_size_px = 3.f;
}

ViewportPanel::~ViewportPanel() = default;

void ViewportPanel::resetView(const StudioModel& model) {
  const SceneMode mode = model.view().scene.mode;
  framed_mode_ = mode;
  dirty_ = true;
  if (mode == SceneMode::Map && model.map().map()) {
    view_ = frameMapView(*model.map().map(), scene_, kFovY_rad);
    return;
  }
  if (mode == SceneMode::Hypothesis && hypothesis_.valid()) {
    // The model's camera frame: up is -y; look from behind and above it.
    Eigen::Vector3f center;
    float radius;
    scene_.bounds(&center, &radius);
    view_ = render::OrbitView();
    view_.target = center;
    view_.up = Eigen::Vector3f(0, -1, 0);
    view_.front = Eigen::Vector3f(0, 0, -1);
    view_.pitch_rad = 0.45f;
    view_.distance_m = 1.1f * radius / std::tan(kFovY_rad / 2);
    return;
  }
  // A little closer than `facet render`'s framing: the panel is wider than
  // tall, and the cloud matters more than the margin around the frustum.
  view_ = render::defaultFrameView(model.geometry(), Eigen::Isometry3d::Identity(), 35.f, 25.f, 0.85f);
  // Aim a quarter of the way from the cloud's centre towards the sensor (the
  // camera frame's origin) so cloud and frustum together sit in the middle.
  view_.target *= 0.75f;
  view_recording_version_ = model.recordingVersion();
}

void ViewportPanel::handleMouse(StudioModel& model, float width_px, float height_px) {
  const ImGuiIO& io = ImGui::GetIO();
  const bool active = ImGui::IsItemActive();
  const ImVec2 d = io.MouseDelta;
  if (active && ImGui::IsMouseDragging(ImGuiMouseButton_Left, kClickSlop_px) && (d.x != 0 || d.y != 0)) {
    // The scene follows the mouse: dragging right moves the eye left.
    view_.yaw_rad -= d.x * kOrbitRadPerPx;
    view_.pitch_rad = std::clamp(view_.pitch_rad + d.y * kOrbitRadPerPx, -1.5f, 1.5f);
    dirty_ = true;
  }
  const bool pan = ImGui::IsMouseDragging(ImGuiMouseButton_Right, 0.f) ||
                   ImGui::IsMouseDragging(ImGuiMouseButton_Middle, 0.f);
  if (active && pan && (d.x != 0 || d.y != 0)) {
    // One pixel moves the target by one pixel's width at the target's depth.
    const float m_per_px = 2.f * view_.distance_m * std::tan(kFovY_rad / 2) / std::max(1.f, height_px);
    const Eigen::Matrix3f R_world_view = view_.camera(kFovY_rad).T_world_view.linear();
    view_.target += m_per_px * (-d.x * R_world_view.col(0) + d.y * R_world_view.col(1));
    dirty_ = true;
  }
  if (ImGui::IsItemHovered() && io.MouseWheel != 0) {
    view_.distance_m =
        std::clamp(view_.distance_m * std::pow(kZoomPerWheelStep, io.MouseWheel), 0.05f, 500.f);
    dirty_ = true;
  }
  // A click (press and release without moving) picks.
  const ImVec2 origin = ImGui::GetItemRectMin();
  if (ImGui::IsItemHovered() && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    press_inside_ = true;
    press_pos_ = io.MousePos;
  }
  if (press_inside_ && ImGui::IsMouseReleased(ImGuiMouseButton_Left)) {
    press_inside_ = false;
    const float dx = io.MousePos.x - press_pos_.x, dy = io.MousePos.y - press_pos_.y;
    if (dx * dx + dy * dy <= kClickSlop_px * kClickSlop_px && ImGui::IsItemHovered())
      pickAt(model, io.MousePos.x - origin.x, io.MousePos.y - origin.y, int(width_px), int(height_px));
  }
}

void ViewportPanel::pickAt(StudioModel& model, float x_px, float y_px, int width_px, int height_px) {
  SceneView& sv = model.view().scene;
  if (sv.mode == SceneMode::Frame) return;
  Eigen::Vector3f o, d;
  viewRay(view_.camera(kFovY_rad), x_px, y_px, width_px, height_px, &o, &d);
  const PickHit hit = pickFeature(pick_index_, o, d, kPickTolerance_px * kFovY_rad / float(std::max(1, height_px)));
  // Picking a map feature also selects its local model in the map editor.
  applyPick(hit, &sv, model.map().selectedId(), [&](int id) { model.map().selectModel(id); });
}

void ViewportPanel::updateScene(StudioModel& model) {
  SceneView& sv = model.view().scene;
  hypothesis_ = sv.hypothesis;
  const recognition::Map* map = model.map().map();
  // The first map opened without a recording is what there is to look at.
  if (map && !had_map_ && !model.hasRecording() && sv.mode == SceneMode::Frame) sv.mode = SceneMode::Map;
  had_map_ = map != nullptr;

  SceneKey key;
  key.mode = sv.mode;
  key.options = sv.options;
  if (sv.mode == SceneMode::Map) {
    key.map_version = model.map().version();
    key.options.selected_model_id = model.map().selectedId();
  } else if (sv.mode == SceneMode::Hypothesis) {
    key.hypothesis_version = hypothesis_.valid() ? hypothesis_.version : ~uint64_t(0) - 1;
  }
  if (sv.mode != SceneMode::Frame && !(key == scene_key_)) {
    // Another map file or hypothesis (not an edit of the same map) is new
    // content: it gets a fresh framing and drops the pick.
    const std::string path = map ? model.map().path().string() : std::string();
    const bool new_content = key.mode != scene_key_.mode || path != scene_map_path_ ||
                             key.hypothesis_version != scene_key_.hypothesis_version;
    if (sv.mode == SceneMode::Map && map)
      buildMapScene(*map, key.options, &scene_, &pick_index_);
    else if (sv.mode == SceneMode::Hypothesis && hypothesis_.valid())
      buildHypothesisScene(*hypothesis_.model, *hypothesis_.query, *hypothesis_.h, hypothesis_.camera, key.options,
                           &scene_, &pick_index_);
    else
      scene_.clear(), pick_index_.clear();
    scene_uploaded_ = false;
    if (new_content && scene_key_.mode == key.mode) sv.options.picked = {};
    scene_key_ = key;
    scene_key_.options.picked = sv.options.picked;
    scene_map_path_ = path;
    if (new_content) scene_framed_ = false;
    dirty_ = true;
  }
  if (sv.mode != SceneMode::Frame && !scene_framed_ && (!scene_.triangles.empty() || !scene_.lines.empty())) {
    resetView(model);
    scene_framed_ = true;
  }
  if (sv.mode != framed_mode_ && (sv.mode == SceneMode::Frame ? !model.geometry().points.empty() : scene_framed_))
    resetView(model);

  // Map mode: the current frame's cloud where the ground truth puts it.
  const Frame* frame = model.frame();
  const bool want_cloud = sv.mode == SceneMode::Map && sv.cloud && map && frame && frame->info.T_world_camera;
  if (want_cloud && cloud_frame_version_ != model.frameVersion()) {
    cloud_.clear();
    const Eigen::Isometry3f T = frame->info.T_world_camera->cast<float>();
    // The cloud is context for the map: at most kMapCloudPoints of it
    // (orbiting redraws every frame).
    const std::vector<render::ColoredVertex>& points = model.geometry().points;
    const size_t step = (points.size() + kMapCloudPoints - 1) / kMapCloudPoints;
    cloud_.points.reserve(points.size() / std::max<size_t>(1, step) + 1);
    for (size_t i = 0; i < points.size(); i += std::max<size_t>(1, step)) {
      render::ColoredVertex v = points[i];
      const Eigen::Vector3f p = T * Eigen::Vector3f(v.x, v.y, v.z);
      v.x = p.x(), v.y = p.y(), v.z = p.z();
      cloud_.points.push_back(v);
    }
    render::appendFrustum(map->camera, *frame->info.T_world_camera, 0.3f, cv::Vec3b(255, 255, 255), &cloud_);
    cloud_frame_version_ = model.frameVersion();
    if (want_cloud == cloud_shown_) scene_uploaded_ = false;
  }
  if (want_cloud != cloud_shown_) cloud_shown_ = want_cloud, scene_uploaded_ = false;
  if (!scene_uploaded_) {
    scene_renderer_->upload(scene_);
    cloud_renderer_->upload(cloud_shown_ ? cloud_ : render::SceneGeometry());
    scene_uploaded_ = true;
    dirty_ = true;
  }
}

void ViewportPanel::renderScene(const StudioModel& model, int width_px, int height_px) {
  const auto t0 = std::chrono::steady_clock::now();
  target_->resize(width_px, height_px);
  target_->bind();
  glDisable(GL_SCISSOR_TEST);  // ImGui's renderer uses it; a stale box would clip the clear
  const render::ViewCamera camera = view_.camera(kFovY_rad);
  const SceneMode mode = model.view().scene.mode;
  if (mode == SceneMode::Frame) {
    frame_renderer_->draw(camera, width_px, height_px, style_);
  } else {
    render::DrawStyle s = style_;
    scene_renderer_->draw(camera, width_px, height_px, s);
    if (cloud_shown_) {
      // The frame cloud after the whole map, in 1 px points: wider points
      // take llvmpipe's wide-point stage (a quad per point on the UI
      // thread), and drawn between the map's triangles and lines they made
      // the studio's frame ~2x slower (bench/studio_view_bench.cpp).
      s.clear = false;
      s.point_size_px = 1.f;
      cloud_renderer_->draw(camera, width_px, height_px, s);
    }
  }
  // Finish here so the time shown is the scene's, not smeared into the UI's.
  glFinish();
  render::OffscreenTarget::unbind();
  scene_draw_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ++scenes_drawn_;
  dirty_ = false;
}

void ViewportPanel::drawToolbar(StudioModel& model) {
  SceneView& sv = model.view().scene;
  if (button("Reset view")) resetView(model);
  tooltip("Frame everything shown (double-click in the view does too)");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(120);
  if (beginCombo("##scene-mode", modeName(sv.mode))) {
    for (SceneMode m : {SceneMode::Frame, SceneMode::Map, SceneMode::Hypothesis})
      if (selectable(modeName(m), sv.mode == m)) sv.mode = m;
    ImGui::EndCombo();
  }
  tooltip("Frame: the current frame's cloud.  Map: the whole map.  Hypothesis: the localisation debugger's pick.");
  if (sv.mode == SceneMode::Frame) {
    ImGui::SameLine();
    ImGui::AlignTextToFramePadding();
    ImGui::TextColored(dimTextColor(), "Point size");
    ImGui::SameLine();
    ImGui::SetNextItemWidth(95);
    int point_size_px = int(style_.point_size_px);
    if (inputInt("px##point-size", &point_size_px, 1, 1)) {
      style_.point_size_px = float(std::clamp(point_size_px, 1, 8));
      dirty_ = true;
    }
    return;
  }
  ImGui::SameLine();
  ImGui::SetNextItemWidth(120);
  if (beginCombo("##color-by", colorByName(sv.options.color_by))) {
    for (ColorBy c : {ColorBy::Segment, ColorBy::Normal, ColorBy::Descriptor})
      if (selectable(colorByName(c), sv.options.color_by == c)) sv.options.color_by = c;
    ImGui::EndCombo();
  }
  tooltip("Colour surfaces by segment, by normal direction (x red, y green, z blue) or by their mean colour");
  ImGui::SameLine();
  checkbox("Surfaces", &sv.options.surfaces);
  ImGui::SameLine();
  checkbox("Lines", &sv.options.lines);
  ImGui::SameLine();
  checkbox("Frusta", &sv.options.frusta);
  ImGui::SameLine();
  checkbox("Edges", &sv.options.edges);
  tooltip("Outline every surface (the selected local model always is); slows orbiting on llvmpipe");
  ImGui::SameLine();
  checkbox("Spin", &model.view().scene.spin);
  tooltip("Turntable: orbit the view slowly");
  if (sv.mode == SceneMode::Map) {
    ImGui::SameLine();
    const Frame* frame = model.frame();
    const bool posed = frame && frame->info.T_world_camera;
    if (!posed) ImGui::BeginDisabled();
    checkbox("Cloud", &sv.cloud);
    if (!posed) ImGui::EndDisabled();
    tooltip(posed ? "The current frame's cloud at its ground-truth pose (orbiting gets slower)"
                  : "Needs a recording with ground-truth poses and a decoded frame");
  }
}

void ViewportPanel::drawInspector(StudioModel& model, const ImVec2& p0, const ImVec2& p1) {
  SceneView& sv = model.view().scene;
  const FeatureRef& ref = sv.options.picked;
  if (!ref.valid() || sv.mode == SceneMode::Frame) return;
  const recognition::LocalModel* lm = nullptr;
  std::string descriptor;
  if (sv.mode == SceneMode::Map && model.map().map()) {
    const recognition::Map& map = *model.map().map();
    const int i = map.indexOf(ref.model_id);
    if (i >= 0) lm = &map.models[size_t(i)];
    descriptor = map.descriptor;
  } else if (sv.mode == SceneMode::Hypothesis && hypothesis_.valid()) {
    lm = ref.query ? hypothesis_.query : hypothesis_.model;
    if (model.map().map()) descriptor = model.map().map()->descriptor;
  }
  if (!lm) return;
  const float height = std::min(p1.y - p0.y - 16.f, ref.kind == FeatureRef::Kind::Surface ? 420.f : 290.f);
  ImGui::SetCursorScreenPos(ImVec2(p1.x - kInspectorWidth_px - 8.f, p0.y + 8.f));
  ImGui::PushStyleColor(ImGuiCol_ChildBg, ImVec4(0.08f, 0.085f, 0.10f, 0.93f));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(10, 8));
  ImGui::PushStyleVar(ImGuiStyleVar_ItemSpacing, ImVec2(8, 4));
  if (ImGui::BeginChild("##feature-inspector", ImVec2(kInspectorWidth_px, height), true,
                        ImGuiWindowFlags_AlwaysUseWindowPadding)) {
    if (drawFeatureInspector(*lm, ref, descriptor)) sv.options.picked = {};
  }
  ImGui::EndChild();
  ImGui::PopStyleVar(2);
  ImGui::PopStyleColor();
}

void ViewportPanel::draw(StudioModel& model) {
  if (uploaded_frame_version_ != model.frameVersion()) {
    frame_renderer_->upload(model.geometry());
    uploaded_frame_version_ = model.frameVersion();
    if (model.view().scene.mode == SceneMode::Frame) dirty_ = true;
  }
  // A new recording gets a fresh framing; a new frame of the same recording
  // keeps the user's view (so playback looks like a video from one place).
  if (model.view().scene.mode == SceneMode::Frame && view_recording_version_ != model.recordingVersion() &&
      !model.geometry().points.empty())
    resetView(model);

  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(4, 4));
  const bool open =
      ImGui::Begin("3-D view", nullptr,
                   kTiledPanelFlags | ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  ImGui::PopStyleVar();
  if (!open) {
    ImGui::End();
    return;
  }
  drawToolbar(model);
  updateScene(model);
  const SceneView& sv = model.view().scene;

  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const int w = std::max(16, int(avail.x)), h = std::max(16, int(avail.y));
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("##scene", ImVec2(float(w), float(h)),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  handleMouse(model, float(w), float(h));
  if (ImGui::IsItemHovered() && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) resetView(model);
  updateScene(model);  // a pick changes the highlighted feature
  if (sv.spin && sv.mode != SceneMode::Frame) {
    view_.yaw_rad += kSpinRadPerFrame;
    dirty_ = true;
  }
  if (target_->width() != w || target_->height() != h) dirty_ = true;
  if (dirty_) renderScene(model, w, h);

  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p1(p0.x + w, p0.y + h);
  // GL's first texture row is the bottom one: flip v.
  dl->AddImage(reinterpret_cast<ImTextureID>(intptr_t(target_->colorTexture())), p0, p1, ImVec2(0, 1),
               ImVec2(1, 0));
  image_rect_px_ = cv::Rect(int(p0.x), int(p0.y), w, h);

  // Overlays sit on a translucent plate so they stay readable over white walls.
  const float line_h = ImGui::GetTextLineHeight();
  auto overlay = [&](ImVec2 at, ImU32 color, const char* text) {
    const ImVec2 ts = ImGui::CalcTextSize(text);
    dl->AddRectFilled(ImVec2(at.x - 5, at.y - 2), ImVec2(at.x + ts.x + 5, at.y + ts.y + 2), IM_COL32(16, 17, 20, 150),
                      3.f);
    dl->AddText(at, color, text);
  };
  auto centred = [&](const char* msg) {
    const ImVec2 ts = ImGui::CalcTextSize(msg);
    dl->AddText(ImVec2(p0.x + (w - ts.x) / 2, p0.y + (h - ts.y) / 2), ImGui::GetColorU32(dimTextColor()), msg);
  };
  const ImU32 hint_color = IM_COL32(200, 204, 212, 220), title_color = IM_COL32(235, 238, 244, 235);
  char text[256];
  if (sv.mode == SceneMode::Frame) {
    const size_t points = model.geometry().points.size();
    if (points == 0) {
      centred(!model.hasRecording()         ? "Open a recording to see its point cloud."
              : !model.frameError().empty() ? "This frame could not be read (see the Frame panel)."
                                            : "This frame has no valid depth to show.");
    } else {
      overlay(ImVec2(p0.x + 10, p1.y - line_h - 8), hint_color,
              "drag: orbit   right-drag: pan   wheel: zoom   double-click: reset");
      if (model.frame()) overlay(ImVec2(p0.x + 10, p0.y + 8), title_color, model.frame()->info.name.c_str());
      // Stride: every n-th pixel in u and v is drawn, to stay under max_view_points.
      std::snprintf(text, sizeof text, "%zu points  \xc2\xb7  pixel stride %d  \xc2\xb7  drawn in %.1f ms", points,
                    model.viewStride(), scene_draw_ms_);
      overlay(ImVec2(p1.x - ImGui::CalcTextSize(text).x - 10, p1.y - line_h - 8), hint_color, text);
    }
  } else if (sv.mode == SceneMode::Map && !model.map().map()) {
    centred("Open a map (Map tab) to see all its local models here.");
  } else if (sv.mode == SceneMode::Hypothesis && !hypothesis_.valid()) {
    centred("No hypothesis to show: localise a frame in the Localise tab and pick one.");
  } else {
    overlay(ImVec2(p0.x + 10, p1.y - line_h - 8), hint_color,
            "drag: orbit   right-drag: pan   wheel: zoom   click: pick   double-click: reset");
    if (sv.mode == SceneMode::Map) {
      const recognition::Map& map = *model.map().map();
      const recognition::LocalModel* sel = model.map().selected();
      std::snprintf(text, sizeof text, "%zu local models%s%s", map.models.size(), sel ? "  \xc2\xb7  selected: " : "",
                    sel ? sel->name.c_str() : "");
    } else {
      std::snprintf(text, sizeof text, "hypothesis: query in local model %d \"%s\"  \xc2\xb7  blue: query",
                    hypothesis_.model->id, hypothesis_.model->name.c_str());
    }
    overlay(ImVec2(p0.x + 10, p0.y + 8), title_color, text);
    std::snprintf(text, sizeof text, "%zu triangles  \xc2\xb7  %zu line vertices  \xc2\xb7  drawn in %.1f ms",
                  scene_.triangles.size() / 3, scene_.lines.size(), scene_draw_ms_);
    overlay(ImVec2(p0.x + 10, p1.y - 2 * line_h - 16), hint_color, text);
    drawInspector(model, p0, p1);
  }
  ImGui::End();
}

}  // namespace facet::ui
