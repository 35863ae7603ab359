#include "ui/panels/recording_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <cstdio>
#include <vector>

#include "ui/panels/widgets.h"

namespace facet::ui {

namespace {

std::vector<std::string> formatChoices() {
  std::vector<std::string> f = {"auto"};
  for (const auto& name : recordingFormats()) f.push_back(name);
  return f;
}

std::string intrinsicsLine(const PinholeIntrinsics& k) {
  char b[160];
  std::snprintf(b, sizeof b, "%dx%d\nfx %.2f  fy %.2f\ncx %.2f  cy %.2f", k.width, k.height, k.fx, k.fy, k.cx,
                k.cy);
  return b;
}

std::string depthUnitLine(double units_per_m) {
  char b[96];
  const char* name = units_per_m == 1000 ? " (millimetres)" : units_per_m == 5000 ? " (TUM, 0.2 mm)" : "";
  std::snprintf(b, sizeof b, "%g per metre%s", units_per_m, name);
  return b;
}

void drawRecordingInfo(const StudioModel& model) {
  const Recording& rec = *model.recording();
  const RgbdCalibration& c = rec.calibration();
  const float label_w = ImGui::CalcTextSize("Colour camera").x + 8.f;
  sectionHeader("Contents");
  if (beginPropertyTable("##recording-info", label_w)) {
    propertyRow("Folder", rec.root().filename().string());
    propertyRow("Format", rec.format());
    char frames[96];
    std::snprintf(frames, sizeof frames, "%zu  (%.1f s)", rec.size(),
                  rec.info(rec.size() - 1).timestamp_s - rec.info(0).timestamp_s);
    propertyRow("Frames", frames);
    const size_t gt = rec.groundTruthCount();
    propertyRow("Ground truth", gt ? "yes, " + std::to_string(gt) + " poses" : std::string("no"));
    propertyRow("Depth camera", intrinsicsLine(c.depth));
    const bool has_color = !rec.info(0).color_path.empty();
    if (has_color) {
      propertyRow("Colour camera", c.registered() ? std::string("same as depth") : intrinsicsLine(c.color));
      if (!c.registered()) {
        const Eigen::Vector3d t_mm = 1000.0 * c.T_color_depth.translation();
        char b[128];
        std::snprintf(b, sizeof b, "colour resampled onto depth\nt = (%.1f, %.1f, %.1f) mm", t_mm.x(),
                      t_mm.y(), t_mm.z());
        propertyRow("Registration", b);
      }
    } else {
      propertyRow("Colour camera", "none (depth only)");
    }
    propertyRow("Depth unit", depthUnitLine(c.depth_units_per_m));
    char fps[32];
    std::snprintf(fps, sizeof fps, "%.1f frames/s", model.playbackFps());
    propertyRow("Playback", fps);
    ImGui::EndTable();
  }
  if (!rec.notes().empty()) {
    sectionHeader("Notes");
    ImGui::PushStyleColor(ImGuiCol_Text, dimTextColor());
    for (const std::string& note : rec.notes()) {
      ImGui::Bullet();
      ImGui::TextWrapped("%s", note.c_str());
    }
    ImGui::PopStyleColor();
  }
}

}  // namespace

void RecordingPanel::draw(StudioModel& model) {
  static const std::vector<std::string> formats = formatChoices();
  if (!initialized_) {
    initialized_ = true;
    path_ = model.requestedPath().string();
    const RecordingOptions& o = model.requestedOptions();
    if (o.calibration_file) calibration_ = o.calibration_file->string();
    for (size_t i = 0; i < formats.size(); ++i)
      if (formats[i] == o.format) format_index_ = int(i);
  }
  if (!ImGui::Begin("Recording", nullptr, kTabbedPanelFlags)) {
    ImGui::End();
    return;
  }
  bool open = false;
  ImGui::TextColored(dimTextColor(), "Folder or depth image");
  ImGui::SetNextItemWidth(-1);
  open |=
      inputTextWithHint("##path", "/path/to/recording", &path_, ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::TextColored(dimTextColor(), "Calibration JSON (optional)");
  ImGui::SetNextItemWidth(-1);
  open |= inputTextWithHint("##calibration", "e.g. assets/calibration/7scenes-kinect.json",
                                   &calibration_, ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::AlignTextToFramePadding();
  ImGui::TextColored(dimTextColor(), "Format");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(110);
  if (beginCombo("##format", formats[size_t(format_index_)].c_str())) {
    for (size_t i = 0; i < formats.size(); ++i)
      if (selectable(formats[i].c_str(), int(i) == format_index_)) format_index_ = int(i);
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  open |= button("Open", ImVec2(-1, 0));
  if (open) {
    RecordingOptions o = model.requestedOptions();
    o.format = formats[size_t(format_index_)];
    o.calibration_file.reset();
    if (!calibration_.empty()) o.calibration_file = calibration_;
    model.openRecording(path_, o);
  }

  if (!model.openError().empty()) {
    ImGui::Spacing();
    errorText(model.hasRecording()
                  ? "Could not open: " + model.openError() + "\n(still showing the previous recording)"
                  : "Could not open: " + model.openError());
  }
  if (model.hasRecording()) {
    drawRecordingInfo(model);
  } else if (model.openError().empty()) {
    ImGui::Spacing();
    ImGui::TextWrapped(
        "Type the path of a TUM RGB-D, 7-Scenes or ICL-NUIM folder (or a single depth "
        "image) and press Enter.");
  }
  ImGui::End();
}

}  // namespace facet::ui
