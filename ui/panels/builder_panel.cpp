// The "Builder" panel (ui/panels/builder_panel.h).
#include "ui/panels/builder_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cstdio>
#include <functional>

#include "ui/panels/widgets.h"

namespace facet::ui {

namespace {

std::string cameraLine(const PinholeIntrinsics& K) {
  char b[96];
  std::snprintf(b, sizeof b, "%dx%d, f %.1f", K.width, K.height, K.fx);
  return b;
}

// A label column of fixed width, then the field filling the rest.
void fieldLabel(const char* label, float width_px) {
  ImGui::AlignTextToFramePadding();
  ImGui::TextColored(dimTextColor(), "%s", label);
  ImGui::SameLine(width_px);
  ImGui::SetNextItemWidth(-1);
}

std::string modelLabel(const recognition::LocalModel& m) { return std::to_string(m.id) + "  " + m.name; }

}  // namespace

void BuilderPanel::draw(StudioModel& model) {
  if (!ImGui::Begin("Builder", nullptr, kTabbedPanelFlags)) {
    ImGui::End();
    return;
  }
  drawSources(model);
  drawJob(model);
  drawAddModel(model);
  drawFeatures(model);
  drawBuildMap(model);
  ImGui::End();
}

void BuilderPanel::drawSources(StudioModel& model) {
  const float label_w = ImGui::CalcTextSize("Recording").x + 12.f;
  if (beginPropertyTable("##sources", label_w)) {
    if (model.hasRecording())
      propertyRow("Recording", model.recording()->root().filename().string() + " (" +
                                   std::to_string(model.frameCount()) + " frames, " +
                                   cameraLine(model.recording()->calibration().depth) + ")");
    else
      propertyRow("Recording", "none");
    if (const recognition::Map* map = model.map().map())
      propertyRow("Map", model.map().path().filename().string() + " (" + std::to_string(map->models.size()) +
                             " local models, " + cameraLine(map->camera) + ")");
    else
      propertyRow("Map", "none");
    ImGui::EndTable();
  }
  if (!builder_.lastMessage().empty()) {
    if (builder_.lastFailed())
      errorText(builder_.lastMessage());
    else
      ImGui::TextColored(dimTextColor(), "%s", builder_.lastMessage().c_str());
  }
}

void BuilderPanel::drawJob(StudioModel& model) {
  const JobRunner& jobs = model.jobs();
  if (const JobProgress* p = jobs.progress()) {
    sectionHeader(jobs.title().c_str());
    const float cancel_w = ImGui::CalcTextSize("Cancel").x + 2 * ImGui::GetStyle().FramePadding.x;
    const float f = p->fraction();
    const std::string stage = p->stage();
    ImGui::ProgressBar(
        f < 0 ? 0.f : f,
        ImVec2(ImGui::GetContentRegionAvail().x - cancel_w - ImGui::GetStyle().ItemSpacing.x, 0),
        stage.c_str());
    ImGui::SameLine();
    if (button("Cancel")) model.jobs().cancel();
    tooltip("Stop the job: a cancelled build writes no map, a cancelled add adds nothing");
    if (p->cancelled()) ImGui::TextColored(dimTextColor(), "cancelling...");
    return;
  }
  // The outcome of this panel's last job (another panel shows its own).
  if (jobs.finishedCount() > 0 && (jobs.title() == kAddModelJob || jobs.title() == kBuildMapJob)) {
    const std::string& line = jobs.lastMessage();  // "Build map: built ..." (the runner names the job)
    if (jobs.lastFailed())
      errorText(line);
    else
      ImGui::TextColored(accentColor(), "%s", line.c_str());
  }
}

void BuilderPanel::drawAddModel(StudioModel& model) {
  if (!collapsingHeader("New local model", ImGuiTreeNodeFlags_DefaultOpen)) return;
  const std::string why = StudioBuilder::cannotAddReason(model);
  const bool busy = model.jobs().busy();
  if (!why.empty()) errorText(why);
  if (why.empty()) {
    const std::vector<std::string> unlike = StudioBuilder::paramsUnlikeMap(model);
    if (!unlike.empty()) {
      std::string names;
      for (const std::string& n : unlike) names += (names.empty() ? "" : "\n") + n;
      ImGui::TextColored(accentColor(), "%zu setting%s differ from the map's build values", unlike.size(),
                         unlike.size() == 1 ? "" : "s");
      tooltip(
          ("New local models are processed with the Settings panel's values; these differ from the ones the "
           "map was built with (Settings: Use the map's values):\n" +
           names)
              .c_str());
    }
  }
  const float label_w = ImGui::CalcTextSize("Notes").x + 16.f;
  fieldLabel("Name", label_w);
  inputTextWithHint("##name", "the frame's name", &notes_.name);
  fieldLabel("Tags", label_w);
  inputTextWithHint("##tags", "comma-separated: kitchen, sink", &notes_.tags);
  fieldLabel("Notes", label_w);
  inputTextWithHint("##notes", "free text", &notes_.notes);

  ImGui::BeginDisabled(!why.empty() || busy);
  const std::string this_frame = "Add this frame (" + std::to_string(model.frameIndex()) + ")###addthis";
  // The name and notes belong to one model: cleared once it is on its way
  // (tags are often shared by the next ones, so they stay).
  auto started = [this](bool ok) {
    if (ok) notes_.name.clear(), notes_.notes.clear();
  };
  if (button(this_frame.c_str())) started(builder_.addCurrentFrame(model, notes_));
  tooltip("Make the current frame a local model of the map, with the name, tags and notes above (undoable)");

  const float add_w = ImGui::CalcTextSize("Add frames").x + 2 * ImGui::GetStyle().FramePadding.x;
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x - add_w - ImGui::GetStyle().ItemSpacing.x);
  inputTextWithHint("##framelist", "frames: 700,702 or 700-704", &frame_list_);
  ImGui::SameLine();
  if (button("Add frames")) started(builder_.addFrameList(model, frame_list_, notes_));
  tooltip(
      "Fuse the listed frames (one viewpoint, several viewing angles; they need poses) into one local model, "
      "in the first frame's camera frame");

  ImGui::AlignTextToFramePadding();
  ImGui::TextColored(dimTextColor(), "current \xc2\xb1");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(ImGui::GetFontSize() * 2.5f);
  inputInt("##k", &around_k_, 0, 0);
  around_k_ = std::clamp(around_k_, 0, 16);
  tooltip("How many frames on each side of the current one");
  ImGui::SameLine();
  ImGui::TextColored(dimTextColor(), "by");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(ImGui::GetFontSize() * 2.5f);
  inputInt("##step", &around_step_, 0, 0);
  around_step_ = std::clamp(around_step_, 1, 60);
  tooltip("Frames between the fused views");
  ImGui::SameLine();
  if (button("Add around")) {
    started(builder_.addFrames(
        model, StudioBuilder::framesAround(model.frameIndex(), around_k_, around_step_, model.frameCount()),
        notes_));
  }
  tooltip("Fuse the current frame and its neighbours (current +- k x step) into one local model");
  ImGui::EndDisabled();

  // Without a map: one for this recording's camera.
  if (!model.map().hasMap() || !why.empty()) {
    const float new_w = ImGui::CalcTextSize("New empty map").x + 2 * ImGui::GetStyle().FramePadding.x;
    ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x - new_w - ImGui::GetStyle().ItemSpacing.x);
    inputText("##emptypath", &empty_map_path_);
    ImGui::SameLine();
    ImGui::BeginDisabled(!model.hasRecording() || busy);
    if (button("New empty map")) builder_.createEmptyMap(model, empty_map_path_, empty_replace_);
    tooltip("Create a map database with no local models for this recording's camera, and open it");
    ImGui::EndDisabled();
    checkbox("Replace an existing file##empty", &empty_replace_);
  }
}

void BuilderPanel::drawBuildMap(StudioModel& model) {
  if (!collapsingHeader("Build a map from this recording")) return;
  const float label_w = ImGui::CalcTextSize("Keyframe move").x + 16.f;
  static const char* const kSelections[] = {"auto", "keyframes", "every", "list"};
  static const char* const kSelectionHelp[] = {"keyframes when every frame has a pose, else every N frames",
                                               "a new keyframe after the motion below", "every N-th frame",
                                               "the listed frames"};
  fieldLabel("Frames", label_w);
  if (beginCombo("##selection", form_.selection.c_str())) {
    for (size_t i = 0; i < 4; ++i) {
      if (selectable(kSelections[i], form_.selection == kSelections[i])) form_.selection = kSelections[i];
      tooltip(kSelectionHelp[i]);
    }
    ImGui::EndCombo();
  }
  tooltip("Which frames become local models");
  const bool keyframes = form_.selection == "auto" || form_.selection == "keyframes";
  if (form_.selection == "every" || form_.selection == "auto") {
    fieldLabel("Every N", label_w);
    inputInt("##everyn", &form_.every_n);
    form_.every_n = std::max(1, form_.every_n);
    tooltip("Every N-th frame (auto: when the recording has no poses)");
  }
  if (keyframes) {
    fieldLabel("Keyframe move", label_w);
    inputDouble("##kfm", &form_.keyframe_translation_m, 0.05, 0.1, "%.2f m");
    form_.keyframe_translation_m = std::max(0.0, form_.keyframe_translation_m);
    tooltip("A new keyframe when the camera moved this far from the last one");
    fieldLabel("Keyframe turn", label_w);
    inputDouble("##kft", &form_.keyframe_turn_deg, 5, 10, "%.0f\xc2\xb0");
    form_.keyframe_turn_deg = std::max(0.0, form_.keyframe_turn_deg);
    tooltip("... or when its optical axis turned this much");
  }
  if (form_.selection == "list") {
    fieldLabel("List", label_w);
    inputTextWithHint("##buildlist", "0,150,300 or 0-10", &frame_list_build_);
    form_.frame_list = frame_list_build_;
  } else {
    fieldLabel("Range", label_w);
    int range[2] = {form_.first, form_.last};
    inputInt2("##range", range);
    form_.first = std::max(0, range[0]);
    form_.last = std::max(-1, range[1]);
    tooltip("First and last frame considered (last -1: to the end)");
  }
  fieldLabel("Fuse radius", label_w);
  inputDouble("##fuse", &form_.fuse_radius_m, 0.01, 0.05, "%.2f m");
  form_.fuse_radius_m = std::max(0.0, form_.fuse_radius_m);
  tooltip("Selected frames this close to a local model's first camera centre are fused into it (0: never)");
  fieldLabel("Descriptor", label_w);
  inputText("##descriptor", &form_.descriptor);
  tooltip("The surfaces' colour histogram spec (HSV16S; none: no histograms)");
  fieldLabel("Output", label_w);
  inputText("##out", &out_path_);
  form_.out_path = out_path_;
  checkbox("Replace an existing file##build", &form_.replace);
  tooltip("Allow the new map to replace a file at the output path (never the open map)");
  ImGui::BeginDisabled(!model.hasRecording() || model.jobs().busy());
  if (button("Build map", ImVec2(-1, 0))) builder_.buildMap(model, form_);
  tooltip(
      "Process the selected frames in the background with the Settings panel's values, write the map "
      "database and open it (Cancel stops it; nothing is written then)");
  ImGui::EndDisabled();
}

void BuilderPanel::drawFeatures(StudioModel& model) {
  if (!collapsingHeader("Features of a local model", ImGuiTreeNodeFlags_DefaultOpen)) return;
  StudioMap& map = model.map();
  if (!map.hasMap()) {
    ImGui::TextColored(dimTextColor(), "Open a map to see its local models' features.");
    return;
  }
  const recognition::Map& m = *map.map();
  const recognition::LocalModel* sel = map.selected();
  ImGui::SetNextItemWidth(-1);
  if (beginCombo("##model", sel ? modelLabel(*sel).c_str() : "choose a local model")) {
    for (const recognition::LocalModel& lm : m.models)
      if (selectable(modelLabel(lm).c_str(), sel && sel->id == lm.id)) map.selectModel(lm.id);
    ImGui::EndCombo();
  }
  tooltip("The local model whose features are listed (also the Map panel's selection)");
  sel = map.selected();
  if (!sel) return;
  const int id = sel->id;
  if (labels_version_ != map.version() || labels_id_ != id) {
    labels_.clear();
    for (size_t i = 0; i < sel->surfaces.size(); ++i) labels_[{0, int(i)}] = sel->surfaces[i].label;
    for (size_t i = 0; i < sel->lines.size(); ++i) labels_[{1, int(i)}] = sel->lines[i].label;
    labels_version_ = map.version();
    labels_id_ = id;
  }
  size_t ignored_s = 0, ignored_l = 0;
  for (const auto& s : sel->surfaces) ignored_s += s.ignored;
  for (const auto& l : sel->lines) ignored_l += l.ignored;
  ImGui::TextColored(dimTextColor(), "%zu surfaces (%zu ignored), %zu lines (%zu ignored)",
                     sel->surfaces.size(), ignored_s, sel->lines.size(), ignored_l);
  if (map.readOnly()) errorText("read-only map: the flags cannot be changed here");
  if (!map.lastMessage().empty()) {
    if (map.lastFailed())
      errorText(map.lastMessage());
    else
      ImGui::TextColored(dimTextColor(), "%s", map.lastMessage().c_str());
  }

  std::function<void()> command;  // applied after the table: it changes the model being drawn
  ImGui::BeginDisabled(map.readOnly() || model.jobs().busy());
  if (ImGui::BeginTabBar("##featuretabs")) {
    for (int kind = 0; kind < 2; ++kind) {
      const size_t n = kind == 0 ? sel->surfaces.size() : sel->lines.size();
      const std::string tab = std::string(kind == 0 ? "Surfaces" : "Lines") + " (" + std::to_string(n) +
                              ")###" + (kind == 0 ? "Surfaces" : "Lines");
      if (!beginTabItem(tab.c_str())) continue;
      const maps::FeatureKind fk = kind == 0 ? maps::FeatureKind::kSurface : maps::FeatureKind::kLine;
      const ImGuiTableFlags tf = ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY |
                                 ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_BordersInnerV;
      // Up to 10 rows, then it scrolls; the map build form stays below.
      const float row_h = ImGui::GetFrameHeight() + 2 * ImGui::GetStyle().CellPadding.y;
      const float rows_h = row_h * float(std::min<size_t>(n + 1, 10)) + 4.f;
      if (ImGui::BeginTable("##features", 4, tf, ImVec2(0, rows_h))) {
        ImGui::TableSetupScrollFreeze(0, 1);
        ImGui::TableSetupColumn("ignore", ImGuiTableColumnFlags_WidthFixed);
        ImGui::TableSetupColumn(kind == 0 ? "area" : "length", ImGuiTableColumnFlags_WidthFixed);
        ImGui::TableSetupColumn(kind == 0 ? "normal" : "direction", ImGuiTableColumnFlags_WidthFixed);
        ImGui::TableSetupColumn("label", ImGuiTableColumnFlags_WidthStretch);
        ImGui::TableHeadersRow();
        for (size_t i = 0; i < n; ++i) {
          const bool ignored = kind == 0 ? sel->surfaces[i].ignored : sel->lines[i].ignored;
          ImGui::PushID(int(i) + kind * 100000);
          ImGui::TableNextRow();
          ImGui::TableSetColumnIndex(0);
          bool tick = ignored;
          const std::string check = std::string(kind == 0 ? "S" : "L") + std::to_string(i);
          if (checkbox(check.c_str(), &tick))
            command = [&map, id, fk, i, tick] { map.setFeatureIgnored(id, fk, {int(i)}, tick); };
          tooltip(kind == 0 ? "Ticked: recognition skips this surface (a person, a moved chair); undoable"
                            : "Ticked: recognition skips this line; undoable");
          ImGui::TableSetColumnIndex(1);
          char b[64];
          Eigen::Vector3d dir;
          if (kind == 0) {
            std::snprintf(b, sizeof b, "%.2f m\xc2\xb2", sel->surfaces[i].area_m2);
            dir = sel->surfaces[i].n;
          } else {
            std::snprintf(b, sizeof b, "%.2f m", sel->lines[i].length_m);
            dir = sel->lines[i].direction;
          }
          ImGui::AlignTextToFramePadding();
          if (ignored)
            ImGui::TextColored(dimTextColor(), "%s", b);
          else
            ImGui::TextUnformatted(b);
          ImGui::TableSetColumnIndex(2);
          std::snprintf(b, sizeof b, "%+.1f %+.1f %+.1f", dir.x(), dir.y(), dir.z());
          ImGui::TextColored(dimTextColor(), "%s", b);
          ImGui::TableSetColumnIndex(3);
          ImGui::SetNextItemWidth(-1);
          std::string& label = labels_[{kind, int(i)}];
          inputTextWithHint("##label", "label", &label);
          if (ImGui::IsItemDeactivatedAfterEdit()) {
            const std::string text = label;
            command = [&map, id, fk, i, text] { map.setFeatureLabel(id, fk, int(i), text); };
          }
          ImGui::PopID();
        }
        ImGui::EndTable();
      }
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }
  ImGui::EndDisabled();
  if (command) command();
}

}  // namespace facet::ui
