#include "ui/panels/viewport_panel.h"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "render/gl.h"
#include "render/snapshot.h"
#include "ui/panels/widgets.h"

namespace facet::ui {

namespace {
constexpr float kOrbitRadPerPx = 0.008f;
constexpr float kZoomPerWheelStep = 0.88f;
constexpr float kFovY_rad = 0.9f;
}  // namespace

ViewportPanel::ViewportPanel()
    : renderer_(std::make_unique<render::SceneRenderer>()),
      target_(std::make_unique<render::OffscreenTarget>(64, 64)) {
  // The cloud is drawn at a pixel stride of 2 (see StudioModelOptions): 3 px
  // points close the gaps between neighbours at the default framing.
  style_.point_size_px = 3.f;
}

ViewportPanel::~ViewportPanel() = default;

void ViewportPanel::resetView(const StudioModel& model) {
  // A little closer than `facet render`'s framing: the panel is wider than
  // tall, and the cloud matters more than the margin around the frustum.
  view_ = render::defaultFrameView(model.geometry(), Eigen::Isometry3d::Identity(), 35.f, 25.f, 0.85f);
  // Aim a quarter of the way from the cloud's centre towards the sensor (the
  // camera frame's origin) so cloud and frustum together sit in the middle.
  view_.target *= 0.75f;
  view_recording_version_ = model.recordingVersion();
  dirty_ = true;
}

void ViewportPanel::handleMouse(float width_px, float height_px) {
  const ImGuiIO& io = ImGui::GetIO();
  const bool active = ImGui::IsItemActive();
  const ImVec2 d = io.MouseDelta;
  if (active && ImGui::IsMouseDragging(ImGuiMouseButton_Left, 0.f) && (d.x != 0 || d.y != 0)) {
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
}

void ViewportPanel::renderScene(int width_px, int height_px) {
  const auto t0 = std::chrono::steady_clock::now();
  target_->resize(width_px, height_px);
  target_->bind();
  glDisable(GL_SCISSOR_TEST);  // ImGui's renderer uses it; a stale box would clip the clear
  renderer_->draw(view_.camera(kFovY_rad), width_px, height_px, style_);
  // Finish here so the time shown is the scene's, not smeared into the UI's.
  glFinish();
  render::OffscreenTarget::unbind();
  scene_draw_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ++scenes_drawn_;
  dirty_ = false;
}

void ViewportPanel::draw(StudioModel& model) {
  if (uploaded_frame_version_ != model.frameVersion()) {
    renderer_->upload(model.geometry());
    uploaded_frame_version_ = model.frameVersion();
    dirty_ = true;
  }
  // A new recording gets a fresh framing; a new frame of the same recording
  // keeps the user's view (so playback looks like a video from one place).
  if (view_recording_version_ != model.recordingVersion() && !model.geometry().points.empty())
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
  if (button("Reset view")) resetView(model);
  ImGui::SameLine();
  ImGui::AlignTextToFramePadding();
  ImGui::TextColored(dimTextColor(), "Point size");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(95);
  int point_size_px = int(style_.point_size_px);
  if (ImGui::InputInt("px##point-size", &point_size_px, 1, 1)) {
    style_.point_size_px = float(std::clamp(point_size_px, 1, 8));
    dirty_ = true;
  }
  const size_t points = model.geometry().points.size();
  if (points > 0) {
    ImGui::SameLine(0, 16);
    ImGui::AlignTextToFramePadding();
    // Stride: every n-th pixel in u and v is drawn, to stay under max_view_points.
    ImGui::TextColored(dimTextColor(), "%zu points  \xc2\xb7  pixel stride %d  \xc2\xb7  drawn in %.1f ms",
                       points, model.viewStride(), scene_draw_ms_);
  }

  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const int w = std::max(16, int(avail.x)), h = std::max(16, int(avail.y));
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("##scene", ImVec2(float(w), float(h)),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  handleMouse(float(w), float(h));
  if (ImGui::IsItemHovered() && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) resetView(model);
  if (target_->width() != w || target_->height() != h) dirty_ = true;
  if (dirty_) renderScene(w, h);

  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p1(p0.x + w, p0.y + h);
  // GL's first texture row is the bottom one: flip v.
  dl->AddImage(reinterpret_cast<ImTextureID>(intptr_t(target_->colorTexture())), p0, p1, ImVec2(0, 1),
               ImVec2(1, 0));
  image_rect_px_ = cv::Rect(int(p0.x), int(p0.y), w, h);

  const float line_h = ImGui::GetTextLineHeight();
  if (points == 0) {
    const char* msg = !model.hasRecording()         ? "Open a recording to see its point cloud."
                      : !model.frameError().empty() ? "This frame could not be read (see the Frame panel)."
                                                    : "This frame has no valid depth to show.";
    const ImVec2 ts = ImGui::CalcTextSize(msg);
    dl->AddText(ImVec2(p0.x + (w - ts.x) / 2, p0.y + (h - ts.y) / 2), ImGui::GetColorU32(dimTextColor()),
                msg);
  } else {
    // Overlays sit on a translucent plate so they stay readable over white walls.
    auto overlay = [&](ImVec2 at, ImU32 color, const char* text) {
      const ImVec2 ts = ImGui::CalcTextSize(text);
      dl->AddRectFilled(ImVec2(at.x - 5, at.y - 2), ImVec2(at.x + ts.x + 5, at.y + ts.y + 2),
                        IM_COL32(16, 17, 20, 150), 3.f);
      dl->AddText(at, color, text);
    };
    overlay(ImVec2(p0.x + 10, p1.y - line_h - 8), IM_COL32(200, 204, 212, 220),
            "drag: orbit   right-drag: pan   wheel: zoom   double-click: reset");
    if (model.frame())
      overlay(ImVec2(p0.x + 10, p0.y + 8), IM_COL32(235, 238, 244, 235), model.frame()->info.name.c_str());
  }
  ImGui::End();
}

}  // namespace facet::ui
