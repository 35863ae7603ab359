#include "ui/panels/frame_panel.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "ui/panels/widgets.h"

namespace facet::ui {

namespace {

ImTextureID texId(const render::Texture2D& t) { return reinterpret_cast<ImTextureID>(intptr_t(t.id())); }

std::string poseText(const Eigen::Isometry3d& T_world_camera) {
  const Eigen::Vector3d t = T_world_camera.translation();
  // The ground-truth rotations of 7-Scenes are not exactly orthonormal:
  // project onto SO(3) so the angle is not inflated by the scale error.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(T_world_camera.linear(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(svd.matrixU() * svd.matrixV().transpose()));
  char b[200];
  std::snprintf(b, sizeof b, "t (%.3f, %.3f, %.3f) m\nangle %.1f\xc2\xb0\naxis (%.2f, %.2f, %.2f)", t.x(),
                t.y(), t.z(), aa.angle() * 180.0 / M_PI, aa.axis().x(), aa.axis().y(), aa.axis().z());
  return b;
}

// The image at `size_px` with a thin border; returns whether it is hovered
// and, if so, the hovered pixel of an image of `image_cols` x `image_rows`.
bool imageWithHover(const render::Texture2D* tex, ImVec2 size_px, int image_cols, int image_rows, int* u,
                    int* v) {
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  if (tex)
    ImGui::Image(texId(*tex), size_px, ImVec2(0, 0), ImVec2(1, 1), ImVec4(1, 1, 1, 1),
                 ImVec4(0.3f, 0.32f, 0.36f, 1.f));
  else
    ImGui::Dummy(size_px);
  if (!tex || !ImGui::IsItemHovered()) return false;
  const ImVec2 m = ImGui::GetIO().MousePos;
  *u = std::clamp(int((m.x - p0.x) / size_px.x * image_cols), 0, image_cols - 1);
  *v = std::clamp(int((m.y - p0.y) / size_px.y * image_rows), 0, image_rows - 1);
  return true;
}

void placeholder(ImVec2 size_px, const char* text) {
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p1(p0.x + size_px.x, p0.y + size_px.y);
  dl->AddRectFilled(p0, p1, IM_COL32(32, 35, 41, 255));
  dl->AddRect(p0, p1, IM_COL32(52, 56, 64, 255));
  const ImVec2 ts = ImGui::CalcTextSize(text);
  dl->AddText(ImVec2(p0.x + (size_px.x - ts.x) / 2, p0.y + (size_px.y - ts.y) / 2),
              ImGui::GetColorU32(dimTextColor()), text);
  ImGui::Dummy(size_px);
}

}  // namespace

FramePanel::FramePanel() = default;
FramePanel::~FramePanel() = default;

void FramePanel::uploadIfChanged(const StudioModel& model) {
  if (!legend_tex_) {
    // The colour bar under the depth image: the same mapping on a ramp of depths.
    RgbdCalibration unit;
    unit.depth_units_per_m = 1000.0;
    cv::Mat ramp(1, 256, CV_16UC1);
    for (int i = 0; i < 256; ++i)
      ramp.at<uint16_t>(0, i) =
          uint16_t(1000.f * (colormap_.near_m + (colormap_.far_m - colormap_.near_m) * i / 255.f));
    legend_tex_ = std::make_unique<render::Texture2D>();
    legend_tex_->upload(colorizeDepth(ramp, unit, colormap_));
  }
  if (uploaded_version_ == model.frameVersion()) return;
  uploaded_version_ = model.frameVersion();
  has_color_ = has_depth_ = false;
  const Frame* f = model.frame();
  if (!f) return;
  const cv::Mat& color = !f->color_bgr.empty() ? f->color_bgr : f->color_registered;
  if (!color.empty()) {
    if (!color_tex_) color_tex_ = std::make_unique<render::Texture2D>();
    color_tex_->upload(color);
    has_color_ = true;
  }
  if (!depth_tex_) depth_tex_ = std::make_unique<render::Texture2D>();
  depth_tex_->upload(colorizeDepth(f->depth_raw, model.recording()->calibration(), colormap_));
  has_depth_ = true;
}

void FramePanel::draw(StudioModel& model) {
  uploadIfChanged(model);
  if (!ImGui::Begin("Frame", nullptr, kTabbedPanelFlags | ImGuiWindowFlags_NoScrollbar)) {
    ImGui::End();
    return;
  }
  const ImGuiStyle& style = ImGui::GetStyle();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  if (!model.hasRecording()) {
    const char* msg = "No recording open: type its path in the Recording panel.";
    const ImVec2 ts = ImGui::CalcTextSize(msg);
    ImGui::SetCursorPos(
        ImVec2(ImGui::GetCursorPosX() + (avail.x - ts.x) / 2, ImGui::GetCursorPosY() + (avail.y - ts.y) / 2));
    ImGui::TextColored(dimTextColor(), "%s", msg);
    ImGui::End();
    return;
  }
  const float controls_h = ImGui::GetFrameHeightWithSpacing();
  const float caption_h = ImGui::GetTextLineHeightWithSpacing();
  const float min_info_w = 250.f;  // room for the pose readout
  const Frame* f = model.frame();
  const float aspect = f ? float(f->depth_raw.cols) / float(std::max(1, f->depth_raw.rows)) : 4.f / 3.f;
  float img_h = std::max(40.f, avail.y - controls_h - caption_h - style.ItemSpacing.y);
  float img_w = img_h * aspect;
  const float max_img_w = (avail.x - min_info_w - 2 * style.ItemSpacing.x) / 2;
  if (img_w > max_img_w) img_w = std::max(40.f, max_img_w), img_h = img_w / aspect;
  const float info_w = std::max(min_info_w, avail.x - 2 * (img_w + style.ItemSpacing.x));
  const ImVec2 img_size(img_w, img_h);

  // Colour, or the frame's features on it.
  bool& show_features_ = model.view().frame_features;
  ImGui::BeginGroup();
  if (show_features_) {
    overlay_.update(model);
    if (overlay_.version() != overlay_uploaded_) {
      overlay_uploaded_ = overlay_.version();
      if (!overlay_.image().empty()) {
        if (!overlay_tex_) overlay_tex_ = std::make_unique<render::Texture2D>();
        overlay_tex_->upload(overlay_.image());
      }
    }
  }
  if (show_features_ && !overlay_.image().empty() && overlay_tex_) {
    int u, v;
    if (imageWithHover(overlay_tex_.get(), img_size, overlay_tex_->width(), overlay_tex_->height(), &u, &v)) {
      const cv::Mat& labels = overlay_.features().planes.labels;
      const int s = labels.empty() ? -1 : labels.at<int>(std::min(v, labels.rows - 1), std::min(u, labels.cols - 1));
      if (s >= 0) {
        const features::PlaneSegment& seg = overlay_.features().planes.segments[size_t(s)];
        ImGui::SetTooltip("segment %d\n%d pixels, %.2f m\xc2\xb2\nnormal (%.2f, %.2f, %.2f)", s, seg.pixel_count,
                          seg.area_m2, seg.n_camera.x(), seg.n_camera.y(), seg.n_camera.z());
      } else {
        ImGui::SetTooltip("no plane segment here");
      }
    }
  } else if (show_features_) {
    placeholder(img_size, overlay_.error().empty() ? "no features" : overlay_.error().c_str());
  } else if (has_color_) {
    int u, v;
    imageWithHover(color_tex_.get(), img_size, color_tex_->width(), color_tex_->height(), &u, &v);
  } else {
    placeholder(img_size, f ? "no colour image" : "frame not readable");
  }
  ImGui::PushStyleVar(ImGuiStyleVar_FramePadding, ImVec2(style.FramePadding.x, 0));
  checkbox("Features", &show_features_);
  ImGui::PopStyleVar();
  tooltip("Show the frame's plane segments (tinted) and 3-D lines on the colour image, extracted with the "
          "Settings panel's values (recomputed when they change)");
  ImGui::SameLine();
  if (show_features_ && overlay_.error().empty()) {
    char b[96];
    std::snprintf(b, sizeof b, "%d segments, %d lines, %.0f ms", overlay_.segmentCount(), overlay_.lineCount(),
                  overlay_.extractMs());
    ImGui::TextColored(dimTextColor(), "%s", b);
  } else {
    ImGui::TextColored(dimTextColor(), "colour");
  }
  ImGui::EndGroup();
  ImGui::SameLine();

  // Depth, with a hover readout in metres and the colour bar.
  ImGui::BeginGroup();
  if (has_depth_ && f) {
    int u, v;
    if (imageWithHover(depth_tex_.get(), img_size, f->depth_raw.cols, f->depth_raw.rows, &u, &v)) {
      const float d_m = depthAtPixel_m(f->depth_raw, model.recording()->calibration(), u, v);
      if (std::isnan(d_m))
        ImGui::SetTooltip("u %d  v %d\nno depth reading", u, v);
      else
        ImGui::SetTooltip("u %d  v %d\n%.3f m", u, v, d_m);
    }
  } else {
    placeholder(img_size, f ? "no depth" : "frame not readable");
  }
  char near_s[16], far_s[16];
  std::snprintf(near_s, sizeof near_s, "%.1f m", colormap_.near_m);
  std::snprintf(far_s, sizeof far_s, "%.0f m", colormap_.far_m);
  const std::string near_label = std::string("depth  ") + near_s;
  ImGui::TextColored(dimTextColor(), "%s", near_label.c_str());
  ImGui::SameLine();
  const float bar_w = std::max(20.f, img_w - ImGui::CalcTextSize(near_label.c_str()).x -
                                         ImGui::CalcTextSize(far_s).x - 2 * style.ItemSpacing.x);
  const float text_h = ImGui::GetTextLineHeight();
  ImGui::SetCursorPosY(ImGui::GetCursorPosY() + text_h * 0.25f);
  ImGui::Image(texId(*legend_tex_), ImVec2(bar_w, text_h * 0.6f));
  ImGui::SameLine();
  ImGui::TextColored(dimTextColor(), "%s", far_s);
  ImGui::EndGroup();
  ImGui::SameLine();

  // What is known about the frame.
  ImGui::BeginGroup();
  {
    const FrameInfo& info = model.recording()->info(model.frameIndex());
    const float label_w = ImGui::CalcTextSize("Valid depth").x + 8.f;
    ImGui::PushID("frame-info");
    if (ImGui::BeginTable("##frame-info", 2, ImGuiTableFlags_SizingFixedFit, ImVec2(info_w, 0))) {
      ImGui::TableSetupColumn("label", ImGuiTableColumnFlags_WidthFixed, label_w);
      ImGui::TableSetupColumn("value", ImGuiTableColumnFlags_WidthStretch);
      propertyRow("Frame", info.name);
      propertyRow("Index", std::to_string(model.frameIndex()) + " of " + std::to_string(model.frameCount()));
      char b[64];
      std::snprintf(b, sizeof b, "%.3f s", info.timestamp_s);
      propertyRow("Time", b);
      if (f) {
        const OrganizedCloud& c = model.cloud();
        std::snprintf(b, sizeof b, "%.1f %%", 100.0 * c.valid_count / std::max(1, c.width * c.height));
        propertyRow("Valid depth", b);
      }
      propertyRow("Pose (GT)", info.T_world_camera ? poseText(*info.T_world_camera) : std::string("none"));
      ImGui::EndTable();
    }
    ImGui::PopID();
    if (!model.frameError().empty()) errorText("Cannot show this frame: " + model.frameError());
  }
  ImGui::EndGroup();

  // Transport.
  if (button("|<")) model.setFrame(0);
  ImGui::SameLine();
  if (button(" < ")) model.step(-1);
  ImGui::SameLine();
  if (button(model.playing() ? "Pause" : "Play",
                    ImVec2(ImGui::CalcTextSize("Pause").x + 2 * style.FramePadding.x, 0)))
    model.togglePlay();
  ImGui::SameLine();
  if (button(" > ")) model.step(+1);
  ImGui::SameLine();
  if (button(">|")) model.setFrame(long(model.frameCount()) - 1);
  ImGui::SameLine();
  int index = int(model.frameIndex());
  ImGui::SetNextItemWidth(-1);
  if (ImGui::SliderInt("##frame", &index, 0, std::max(0, int(model.frameCount()) - 1), "frame %d",
                       ImGuiSliderFlags_AlwaysClamp))
    model.setFrame(index);
  ImGui::End();
}

}  // namespace facet::ui
