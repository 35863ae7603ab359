#include "ui/panels/localise_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "ui/panels/widgets.h"

namespace facet::ui {

using recognition::FeatureFate;
using recognition::FeatureMatch;
using recognition::Hypothesis;

namespace {

ImTextureID texId(const render::Texture2D& t) { return reinterpret_cast<ImTextureID>(intptr_t(t.id())); }

ImU32 pairColor(int k, int alpha = 255) {
  const cv::Vec3b c = matchColorBgr(k);
  return IM_COL32(c[2], c[1], c[0], alpha);
}

std::string printf1(const char* fmt, double a, double b = 0, double c = 0) {
  char text[200];
  std::snprintf(text, sizeof text, fmt, a, b, c);
  return text;
}

std::string modelLabel(const recognition::Map& map, int index) {
  if (index < 0 || size_t(index) >= map.models.size()) return "?";
  const auto& m = map.models[size_t(index)];
  return "#" + std::to_string(m.id) + " " + m.name;
}

// A horizontal bar of `value` on a scale of +-max_abs centred in `width`:
// green to the right for evidence for the match, red to the left against.
void llrBar(float value, float max_abs, float width) {
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const float h = ImGui::GetTextLineHeight();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const float mid = p0.x + width * 0.5f;
  const float len = max_abs > 0 ? std::clamp(value / max_abs, -1.f, 1.f) * width * 0.5f : 0.f;
  dl->AddRectFilled(ImVec2(p0.x, p0.y + 2), ImVec2(p0.x + width, p0.y + h - 2), IM_COL32(36, 39, 46, 255));
  dl->AddRectFilled(ImVec2(std::min(mid, mid + len), p0.y + 2), ImVec2(std::max(mid, mid + len), p0.y + h - 2),
                    value >= 0 ? IM_COL32(92, 190, 110, 255) : IM_COL32(225, 90, 80, 255));
  dl->AddLine(ImVec2(mid, p0.y), ImVec2(mid, p0.y + h), IM_COL32(120, 125, 135, 255));
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", value);
  dl->AddText(ImVec2(p0.x + 3, p0.y), IM_COL32(235, 235, 235, 255), text);
  ImGui::Dummy(ImVec2(width, h));
}

// P(H|Z) as an amber bar with its value; drawn by hand (a ProgressBar of
// text height shifts the row's baseline).
void posteriorBar(double p, float width) {
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const float h = ImGui::GetTextLineHeight();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(ImVec2(p0.x, p0.y + 1), ImVec2(p0.x + width, p0.y + h - 1), IM_COL32(36, 39, 46, 255), 2.f);
  const float f = float(std::clamp(p, 0.0, 1.0));
  if (f > 0) dl->AddRectFilled(ImVec2(p0.x, p0.y + 1), ImVec2(p0.x + std::max(1.f, f * width), p0.y + h - 1),
                               IM_COL32(217, 166, 38, 255), 2.f);
  char text[32];
  if (p > 0 && p < 0.001) std::snprintf(text, sizeof text, "%.0e", p);
  else std::snprintf(text, sizeof text, "%.3f", p);
  const ImVec2 ts = ImGui::CalcTextSize(text);
  dl->AddText(ImVec2(p0.x + width - ts.x - 4, p0.y), f > 0.6f ? IM_COL32(20, 20, 20, 255) : IM_COL32(230, 230, 230, 255), text);
  ImGui::Dummy(ImVec2(width, h));
}

ImVec4 fateColor(FeatureFate f) {
  switch (f) {
    case FeatureFate::kMatched: return ImVec4(0.45f, 0.85f, 0.5f, 1.f);
    case FeatureFate::kNotInView:
    case FeatureFate::kIgnored: return dimTextColor();
    default: return ImVec4(1.f, 0.62f, 0.35f, 1.f);
  }
}

// Heat-map colour of a similarity h in [0, 1] (-1: no histograms).
ImU32 heatColor(float h) {
  if (h < 0) return IM_COL32(45, 47, 54, 255);
  const float x = std::clamp(h, 0.f, 1.f);
  // Dark blue -> teal -> yellow: readable on the dark theme, monotone in brightness.
  const float r = x < 0.5f ? 20 + 40 * x : 40 + 430 * (x - 0.5f);
  const float g = 30 + 200 * x;
  const float b = x < 0.5f ? 90 + 120 * x : 150 - 260 * (x - 0.5f);
  return IM_COL32(int(std::clamp(r, 0.f, 255.f)), int(g), int(std::clamp(b, 0.f, 255.f)), 255);
}

void queryImageTooltip(const StudioLocalize& loc, ImVec2 p0, ImVec2 size);

}  // namespace

LocalisePanel::LocalisePanel() = default;
LocalisePanel::~LocalisePanel() = default;

void LocalisePanel::uploadIfChanged(const StudioLocalize& loc) {
  if (uploaded_version_ == loc.version()) return;
  uploaded_version_ = loc.version();
  const LocalizeOutcome* o = loc.outcome();
  const Hypothesis* h = loc.selectedHypothesis();
  const cv::Mat q = o ? tintedQueryImage(*o, h) : cv::Mat();
  const cv::Mat m = o && h ? modelImage(*o->map, h->model, h) : cv::Mat();
  if (q.empty()) {
    query_tex_.reset();
  } else {
    if (!query_tex_) query_tex_ = std::make_unique<render::Texture2D>();
    query_tex_->upload(q);
  }
  if (m.empty()) {
    model_tex_.reset();
  } else {
    if (!model_tex_) model_tex_ = std::make_unique<render::Texture2D>();
    model_tex_->upload(m);
  }
}

void LocalisePanel::draw(StudioModel& model) {
  StudioLocalize& loc = model.localize();
  if (ImGui::Begin("Localise", nullptr, kTabbedPanelFlags)) {
    uploadIfChanged(loc);
    const ImGuiIO& io = ImGui::GetIO();
    if (ImGui::IsWindowFocused(ImGuiFocusedFlags_RootAndChildWindows) && !io.WantTextInput) {
      // PageUp/PageDown by name; '[' and ']' by key code: ImGui 1.86 names no
      // such keys, and its GLFW backend indexes keys by GLFW code (= ASCII).
      if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_PageUp)) || ImGui::IsKeyPressed('[')) loc.previous();
      if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_PageDown)) || ImGui::IsKeyPressed(']')) loc.next();
    }
    drawQueryRow(model);
    if (const auto* r = loc.result()) {
      ImGui::TextColored(r->known ? ImVec4(0.45f, 0.85f, 0.5f, 1.f) : accentColor(), "%s",
                         r->known ? "KNOWN" : "UNKNOWN");
      ImGui::SameLine();
      ImGui::TextWrapped("%s  [%s; %d hypotheses, %.0f + %.0f ms]", r->decision.c_str(),
                         loc.outcome()->query_name.c_str(), r->generated, loc.outcome()->processing_ms,
                         r->times.total_ms);
      const float left_w = std::min(390.f, ImGui::GetContentRegionAvail().x * 0.42f);
      ImGui::BeginChild("##ranked", ImVec2(left_w, 0), false);
      drawRanked(loc);
      ImGui::EndChild();
      ImGui::SameLine();
      ImGui::BeginChild("##detail", ImVec2(0, 0), false);
      if (ImGui::BeginTabBar("##localise tabs")) {
        // As the studio's tab strips: while the model's tab differs from the
        // one shown last frame (a script chose it), that tab is forced.
        const bool forced = int(loc.tab()) != shown_tab_;
        static const char* const kTabs[] = {"Terms", "Images", "Similarity", "Ground truth"};
        int visible = -1;
        for (int k = 0; k < 4; ++k) {
          const ImGuiTabItemFlags f = forced && int(loc.tab()) == k ? ImGuiTabItemFlags_SetSelected : 0;
          if (!beginTabItem(kTabs[k], nullptr, f)) continue;
          visible = k;
          switch (LocaliseTab(k)) {
            case LocaliseTab::Terms: drawTerms(loc); break;
            case LocaliseTab::Images: drawImages(loc); break;
            case LocaliseTab::Similarity: drawSimilarity(loc); break;
            case LocaliseTab::GroundTruth: drawTruth(loc); break;
          }
          ImGui::EndTabItem();
        }
        ImGui::EndTabBar();
        if (!forced && visible >= 0) loc.showTab(LocaliseTab(visible));
        shown_tab_ = visible;
      }
      ImGui::EndChild();
    } else if (!loc.running(model)) {
      ImGui::Spacing();
      ImGui::TextColored(dimTextColor(), "%s",
                         model.map().hasMap()
                             ? "Localise the current frame or a file to see the ranked hypotheses here."
                             : "Open a map (Map tab) to localise against, then localise a frame here.");
    }
  }
  ImGui::End();
}

void LocalisePanel::drawQueryRow(StudioModel& model) {
  StudioLocalize& loc = model.localize();
  const bool busy = model.jobs().busy();
  ImGui::BeginDisabled(busy || !model.frame() || !model.map().hasMap());
  if (button("Localise this frame")) loc.localizeCurrentFrame(model);
  ImGui::EndDisabled();
  tooltip(!model.map().hasMap() ? "Open a map first (Map tab): there is nothing to localise against"
          : !model.frame()      ? "Open a recording first (Recording tab): there is no current frame"
          : busy                ? "Busy: another job is running"
                                : "Recognise the place of the studio's current frame in the open map, with the "
                                  "session's parameters");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(std::max(120.f, ImGui::GetContentRegionAvail().x - 240.f));
  const bool enter = inputTextWithHint("##query path", "or a recording folder / depth image", &path_,
                                              ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  ImGui::BeginDisabled(busy || !model.map().hasMap());
  if (button("Localise file") || (enter && !busy)) loc.localizeFile(model, path_, model.requestedOptions());
  ImGui::EndDisabled();
  tooltip(!model.map().hasMap() ? "Open a map first (Map tab): there is nothing to localise against"
                                : "Open the path (with the Recording tab's calibration and format) and localise its "
                                  "first frame");
  ImGui::SameLine();
  ImGui::BeginDisabled(!loc.hasResult() || busy);
  if (button("Rerun")) loc.rerun(model);
  ImGui::EndDisabled();
  tooltip("Localise the last query again (it reruns by itself when parameters or the map change)");
  if (loc.running(model)) {
    const JobProgress* p = model.jobs().progress();
    const float f = p ? p->fraction() : -1.f;
    ImGui::ProgressBar(f < 0 ? float(std::fmod(ImGui::GetTime() * 0.5, 1.0)) : f, ImVec2(220, 0),
                       p ? p->stage().c_str() : "");
    ImGui::SameLine();
    if (smallButton("Cancel")) model.jobs().cancel();
    tooltip("Stop localising; the shown result stays");
  } else if (loc.lastFailed()) {
    errorText(loc.lastMessage());
  }
}

void LocalisePanel::drawRanked(StudioLocalize& loc) {
  const auto& r = *loc.result();
  const recognition::Map& map = *loc.resultMap();
  const auto* truth = loc.outcome()->truth ? &*loc.outcome()->truth : nullptr;
  ImGui::BeginDisabled(loc.selectedIndex() <= 0);
  if (button("< Prev")) loc.previous();
  ImGui::EndDisabled();
  tooltip("The previous (better) hypothesis  [ or PageUp");
  ImGui::SameLine();
  ImGui::BeginDisabled(loc.selectedIndex() + 1 >= int(loc.hypothesisCount()));
  if (button("Next >")) loc.next();
  ImGui::EndDisabled();
  tooltip("The next (worse) hypothesis  ] or PageDown");
  ImGui::SameLine();
  ImGui::TextColored(dimTextColor(), "%d of %zu", loc.hypothesisCount() ? loc.selectedIndex() + 1 : 0,
                     loc.hypothesisCount());
  if (truth) {
    ImGui::SameLine();
    if (truth->fchi > 0)
      ImGui::TextColored(accentColor(), "first correct: %d", truth->fchi);
    else
      ImGui::TextColored(errorColor(), "no correct hypothesis");
  }
  const ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY | ImGuiTableFlags_SizingFixedFit |
                                ImGuiTableFlags_BordersInnerV;
  if (!ImGui::BeginTable("##hypotheses", truth ? 6 : 5, flags)) return;
  ImGui::TableSetupScrollFreeze(0, 1);
  ImGui::TableSetupColumn("#", ImGuiTableColumnFlags_WidthFixed, 22);
  ImGui::TableSetupColumn("local model", ImGuiTableColumnFlags_WidthStretch);
  ImGui::TableSetupColumn("nats", ImGuiTableColumnFlags_WidthFixed, 44);
  ImGui::TableSetupColumn("posterior", ImGuiTableColumnFlags_WidthFixed, 78);
  ImGui::TableSetupColumn("gen", ImGuiTableColumnFlags_WidthFixed, 30);
  if (truth) ImGui::TableSetupColumn("GT", ImGuiTableColumnFlags_WidthFixed, 22);
  ImGui::TableHeadersRow();
  // Keys and buttons can move the selection off the visible rows: follow it.
  const bool scroll_to_selected = scrolled_version_ != loc.version();
  scrolled_version_ = loc.version();
  for (size_t i = 0; i < r.ranked.size(); ++i) {
    const Hypothesis& h = r.ranked[i];
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    const std::string label = std::to_string(i + 1) + "##rank" + std::to_string(i);
    // The selected row in the accent colour (the theme's header grey is too faint for "this one").
    ImGui::PushStyleColor(ImGuiCol_Header, ImVec4(0.55f, 0.43f, 0.10f, 0.55f));
    if (selectable(label.c_str(), int(i) == loc.selectedIndex(), ImGuiSelectableFlags_SpanAllColumns))
      loc.select(int(i));
    ImGui::PopStyleColor();
    if (int(i) == loc.selectedIndex() && scroll_to_selected) ImGui::SetScrollHereY(0.5f);
    ImGui::TableSetColumnIndex(1);
    ImGui::TextUnformatted(modelLabel(map, h.model).c_str());
    if (!h.in_place) {
      // Outside every local model's place: the prior held it back (and as
      // the best it would be "unknown place").
      ImGui::SameLine();
      ImGui::TextColored(dimTextColor(), "(outside)");
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("The pose is outside every local model's place: prior %.0f nats", h.log_prior);
    }
    ImGui::TableSetColumnIndex(2);
    ImGui::Text("%.1f", h.score);
    ImGui::TableSetColumnIndex(3);
    posteriorBar(h.posterior, ImGui::GetContentRegionAvail().x);
    ImGui::TableSetColumnIndex(4);
    ImGui::TextColored(dimTextColor(), "%d", h.generated_rank + 1);
    if (truth) {
      ImGui::TableSetColumnIndex(5);
      if (i < truth->correct.size() && truth->correct[i]) ImGui::TextColored(ImVec4(0.45f, 0.85f, 0.5f, 1.f), "ok");
    }
  }
  ImGui::EndTable();
}

void LocalisePanel::drawTerms(const StudioLocalize& loc) {
  const Hypothesis* h = loc.selectedHypothesis();
  if (!h) return ImGui::TextColored(dimTextColor(), "No hypothesis.");
  const recognition::Map& map = *loc.resultMap();
  const auto& M = map.models[size_t(h->model)];
  const Eigen::Vector3d t = h->T_model_query.translation();
  ImGui::PushStyleColor(ImGuiCol_Text, dimTextColor());
  ImGui::TextWrapped("%s: %.1f nats from %zu surfaces + %zu lines%s; |t| %.2f m; seeds query S%d,S%d -> model S%d,S%d",
                     modelLabel(map, h->model).c_str(), h->score, h->surfaces.size(), h->lines.size(),
                     h->free_space_llr != 0 ? printf1(" %.0f free space", h->free_space_llr).c_str() : "",
                     t.norm(), h->seed_query[0], h->seed_query[1], h->seed_model[0], h->seed_model[1]);
  ImGui::PopStyleColor();
  float max_abs = 1;
  for (const auto* v : {&h->surfaces, &h->lines})
    for (const FeatureMatch& m : *v)
      max_abs = std::max({max_abs, std::abs(m.llr()), std::abs(m.direction_llr), std::abs(m.position_llr)});
  const ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY | ImGuiTableFlags_SizingFixedFit |
                                ImGuiTableFlags_BordersInnerV;
  if (!ImGui::BeginTable("##terms", 8, flags)) return;
  ImGui::TableSetupScrollFreeze(0, 1);
  ImGui::TableSetupColumn("query", ImGuiTableColumnFlags_WidthFixed, 52);
  ImGui::TableSetupColumn("model", ImGuiTableColumnFlags_WidthFixed, 38);
  ImGui::TableSetupColumn("LLR", ImGuiTableColumnFlags_WidthFixed, 76);
  ImGui::TableSetupColumn("normal", ImGuiTableColumnFlags_WidthFixed, 58);
  ImGui::TableSetupColumn("offset", ImGuiTableColumnFlags_WidthFixed, 58);
  ImGui::TableSetupColumn("descr", ImGuiTableColumnFlags_WidthFixed, 38);
  ImGui::TableSetupColumn("Mahal2", ImGuiTableColumnFlags_WidthFixed, 66);
  ImGui::TableSetupColumn("h", ImGuiTableColumnFlags_WidthStretch);
  ImGui::TableHeadersRow();
  auto row = [&](const FeatureMatch& m, bool surface, int k) {
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    if (surface) {
      // The pair's colour, as in the images.
      const ImVec2 p = ImGui::GetCursorScreenPos();
      const float s = ImGui::GetTextLineHeight() - 4;
      ImGui::GetWindowDrawList()->AddRectFilled(ImVec2(p.x, p.y + 2), ImVec2(p.x + s, p.y + 2 + s), pairColor(k));
      ImGui::Dummy(ImVec2(s, s));
      ImGui::SameLine();
    }
    ImGui::Text("%s%d", surface ? "S" : "L", m.query);
    ImGui::TableSetColumnIndex(1);
    if (surface && m.neighbour_model >= 0)
      ImGui::Text("n%d", m.neighbour_surface);
    else
      ImGui::Text("%s%d", surface ? "S" : "L", m.model);
    if (surface && size_t(m.model) < M.surfaces.size() && ImGui::IsItemHovered())
      ImGui::SetTooltip("%.2f m2, %d px%s%s", M.surfaces[size_t(m.model)].area_m2,
                        M.surfaces[size_t(m.model)].pixel_count,
                        M.surfaces[size_t(m.model)].label.empty() ? "" : ", ",
                        M.surfaces[size_t(m.model)].label.c_str());
    ImGui::TableSetColumnIndex(2);
    llrBar(m.llr(), max_abs, 76);
    ImGui::TableSetColumnIndex(3);
    llrBar(m.direction_llr, max_abs, 58);
    ImGui::TableSetColumnIndex(4);
    llrBar(m.position_llr, max_abs, 58);
    ImGui::TableSetColumnIndex(5);
    ImGui::Text("%+.1f", m.descriptor_llr);
    ImGui::TableSetColumnIndex(6);
    ImGui::Text("%.1f / %.1f", m.direction_mahal2, m.position_mahal2);
    ImGui::TableSetColumnIndex(7);
    if (m.similarity >= 0) ImGui::Text("%.2f", m.similarity);
    else ImGui::TextColored(dimTextColor(), "-");
  };
  for (size_t k = 0; k < h->surfaces.size(); ++k) row(h->surfaces[k], true, int(k));
  for (size_t k = 0; k < h->lines.size(); ++k) row(h->lines[k], false, int(k));
  ImGui::EndTable();
}

void LocalisePanel::drawImages(const StudioLocalize& loc) {
  const Hypothesis* h = loc.selectedHypothesis();
  const recognition::Map& map = *loc.resultMap();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float caption_h = ImGui::GetTextLineHeightWithSpacing();
  const float w = (avail.x - ImGui::GetStyle().ItemSpacing.x) * 0.5f;
  const float ih = std::max(40.f, avail.y - caption_h - 4);
  const float x0 = ImGui::GetCursorPosX();
  auto show = [&](const render::Texture2D* tex, const char* caption, const char* missing) {
    ImGui::BeginGroup();
    ImGui::PushClipRect(ImGui::GetCursorScreenPos(),
                        ImVec2(ImGui::GetCursorScreenPos().x + w, ImGui::GetCursorScreenPos().y + avail.y), true);
    float dw = w, dh = ih;
    if (tex && tex->width() > 0) {
      const float aspect = float(tex->height()) / float(tex->width());
      dh = std::min(ih, w * aspect), dw = dh / aspect;
      const ImVec2 p0 = ImGui::GetCursorScreenPos();
      ImGui::Image(texId(*tex), ImVec2(dw, dh), ImVec2(0, 0), ImVec2(1, 1), ImVec4(1, 1, 1, 1),
                   ImVec4(0.3f, 0.32f, 0.36f, 1.f));
      if (tex == query_tex_.get() && ImGui::IsItemHovered()) queryImageTooltip(loc, p0, ImVec2(dw, dh));
    } else {
      dh = std::min(ih, w * 0.75f);
      const ImVec2 p0 = ImGui::GetCursorScreenPos();
      ImGui::GetWindowDrawList()->AddRectFilled(p0, ImVec2(p0.x + dw, p0.y + dh), IM_COL32(32, 35, 41, 255));
      ImGui::GetWindowDrawList()->AddText(ImVec2(p0.x + 8, p0.y + dh / 2), ImGui::GetColorU32(dimTextColor()), missing);
      ImGui::Dummy(ImVec2(dw, dh));
    }
    ImGui::TextColored(dimTextColor(), "%s", caption);
    ImGui::PopClipRect();
    ImGui::EndGroup();
  };
  show(query_tex_.get(), ("query " + loc.outcome()->query.name).c_str(), "no query image");
  ImGui::SameLine(x0 + w + ImGui::GetStyle().ItemSpacing.x);
  show(model_tex_.get(), h ? ("model " + modelLabel(map, h->model)).c_str() : "model", "the model has no thumbnail");
}

namespace {

// Which query surface is under the mouse, and what it matched.
void queryImageTooltip(const StudioLocalize& loc, ImVec2 p0, ImVec2 size) {
  const LocalizeOutcome& o = *loc.outcome();
  if (o.labels.empty()) return;
  const ImVec2 m = ImGui::GetIO().MousePos;
  const int u = std::clamp(int((m.x - p0.x) / size.x * o.labels.cols), 0, o.labels.cols - 1);
  const int v = std::clamp(int((m.y - p0.y) / size.y * o.labels.rows), 0, o.labels.rows - 1);
  const int segment = o.labels.at<int>(v, u);
  if (segment < 0) return;
  const auto it = std::find(o.surface_segment.begin(), o.surface_segment.end(), segment);
  if (it == o.surface_segment.end()) {
    ImGui::SetTooltip("segment %d: not among the query's most informative surfaces", segment);
    return;
  }
  const int q = int(it - o.surface_segment.begin());
  const Hypothesis* h = loc.selectedHypothesis();
  if (h)
    for (const FeatureMatch& fm : h->surfaces)
      if (fm.query == q) {
        ImGui::SetTooltip("query S%d -> model S%d, LLR %.1f nats", q, fm.model, fm.llr());
        return;
      }
  ImGui::SetTooltip("query S%d: unmatched under this hypothesis", q);
}

}  // namespace

void LocalisePanel::drawSimilarity(const StudioLocalize& loc) {
  const Hypothesis* h = loc.selectedHypothesis();
  if (!h) return ImGui::TextColored(dimTextColor(), "No hypothesis.");
  const auto& q = *loc.query();
  const auto& M = loc.resultMap()->models[size_t(h->model)];
  const std::vector<float>& sim = loc.selectedSimilarity();
  const size_t nq = q.surfaces.size(), nm = M.surfaces.size();
  if (nq == 0 || nm == 0 || sim.size() != nq * nm)
    return ImGui::TextColored(dimTextColor(), "No surfaces to compare.");
  ImGui::PushStyleColor(ImGuiCol_Text, dimTextColor());
  ImGui::TextWrapped("Descriptor similarity h: query surfaces (rows) x model surfaces (columns); matched pairs "
                     "outlined in their colour.");
  ImGui::PopStyleColor();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float label_w = 26.f;
  const float cell =
      std::clamp(std::min((avail.x - label_w - 70) / float(nm), (avail.y - 8 - ImGui::GetTextLineHeight()) / float(nq)),
                 3.f, 22.f);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const float top_h = ImGui::GetTextLineHeight();
  const ImVec2 o(p0.x + label_w, p0.y + top_h + 2);
  for (size_t j = 0; j < nm; j += 5)
    dl->AddText(ImVec2(o.x + j * cell, p0.y), ImGui::GetColorU32(dimTextColor()), std::to_string(j).c_str());
  int hover_i = -1, hover_j = -1;
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  for (size_t i = 0; i < nq; ++i)
    for (size_t j = 0; j < nm; ++j) {
      const ImVec2 a(o.x + j * cell, o.y + i * cell), b(a.x + cell - 1, a.y + cell - 1);
      dl->AddRectFilled(a, b, heatColor(sim[i * nm + j]));
      if (mouse.x >= a.x && mouse.x < b.x + 1 && mouse.y >= a.y && mouse.y < b.y + 1) hover_i = int(i), hover_j = int(j);
    }
  for (size_t k = 0; k < h->surfaces.size(); ++k) {
    const FeatureMatch& m = h->surfaces[k];
    if (m.query < 0 || size_t(m.query) >= nq || m.model < 0 || size_t(m.model) >= nm) continue;
    const ImVec2 a(o.x + m.model * cell - 1, o.y + m.query * cell - 1);
    dl->AddRect(a, ImVec2(a.x + cell + 1, a.y + cell + 1), pairColor(int(k)), 0, 0, 2.f);
  }
  // Every 5th index along both axes.
  for (size_t i = 0; i < nq; i += 5)
    dl->AddText(ImVec2(p0.x, o.y + i * cell + (cell - ImGui::GetTextLineHeight()) / 2),
                ImGui::GetColorU32(dimTextColor()), std::to_string(i).c_str());
  // Legend.
  const float lx = o.x + nm * cell + 14, lh = std::min(120.f, nq * cell);
  for (int s = 0; s < 20; ++s)
    dl->AddRectFilled(ImVec2(lx, o.y + lh * (19 - s) / 20.f), ImVec2(lx + 12, o.y + lh * (20 - s) / 20.f),
                      heatColor(s / 19.f));
  dl->AddText(ImVec2(lx + 16, o.y - 2), ImGui::GetColorU32(dimTextColor()), "1");
  dl->AddText(ImVec2(lx + 16, o.y + lh - ImGui::GetTextLineHeight()), ImGui::GetColorU32(dimTextColor()), "0");
  ImGui::Dummy(ImVec2(label_w + nm * cell + 60, top_h + nq * cell + 4));
  if (hover_i >= 0 && ImGui::IsWindowHovered()) {
    const float v = sim[size_t(hover_i) * nm + size_t(hover_j)];
    ImGui::SetTooltip("query S%d x model S%d: h %s", hover_i, hover_j, v < 0 ? "- (no histogram)" : printf1("%.2f", v).c_str());
  }
}

void LocalisePanel::drawTruth(StudioLocalize& loc) {
  const LocalizeOutcome& o = *loc.outcome();
  const recognition::Map& map = *o.map;
  if (!o.truth) {
    ImGui::TextWrapped("%s", !o.T_map_query_gt ? "The query has no ground-truth pose."
                             : "The map has no poses from this recording (poses_known off, or built from another "
                               "recording, not of the same synthetic benchmark): its frame is not the ground truth's.");
    return;
  }
  const auto& g = *o.truth;
  if (g.fchi > 0) {
    ImGui::TextWrapped("First correct hypothesis: rank %d. Best hypothesis off by %.2f m, %.1f deg.", g.fchi,
                       g.top_error_m, g.top_error_deg);
  } else {
    ImGui::PushStyleColor(ImGuiCol_Text, errorColor());
    ImGui::TextWrapped("No ranked hypothesis is correct (0.2 m, 10 deg). Best off by %.2f m, %.1f deg.",
                       g.top_error_m, g.top_error_deg);
    ImGui::PopStyleColor();
  }
  if (g.expected_model < 0) {
    ImGui::TextWrapped("No local model is within 0.5 m and 30 deg of the query: it is not at a mapped place "
                       "(\"unknown\" is the right answer).");
    return;
  }
  ImGui::AlignTextToFramePadding();
  ImGui::Text("Should have won: %s (%.2f m, %.0f deg away), %s", modelLabel(map, g.expected_model).c_str(),
              g.expected_distance_m, g.expected_angle_deg,
              g.expected_rank > 0 ? printf1("ranked %.0f", g.expected_rank).c_str() : "not ranked");
  if (g.expected_rank > 0) {
    ImGui::SameLine();
    if (smallButton("Select it")) loc.select(g.expected_rank - 1);
    tooltip("Select that local model's best hypothesis in the ranked list");
  }
  if (!o.expected) return;
  const auto& ex = *o.expected;
  ImGui::TextWrapped("At the ground-truth pose it scores %.1f nats (best: %.1f): %d of %zu surfaces, %d of %zu lines match.",
              ex.scored.score, o.result.score, ex.matchedSurfaces(), ex.surfaces.size(), ex.matchedLines(),
              ex.lines.size());
  checkbox("Failed only", &failed_only_);
  tooltip("Hide the features that matched");
  if (failed_only_ && ex.matchedSurfaces() == int(ex.surfaces.size()) && ex.matchedLines() == int(ex.lines.size())) {
    ImGui::TextColored(dimTextColor(), "Every feature of it matched.");
    return;
  }
  const ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY | ImGuiTableFlags_SizingFixedFit |
                                ImGuiTableFlags_BordersInnerV;
  if (!ImGui::BeginTable("##fates", 3, flags)) return;
  ImGui::TableSetupScrollFreeze(0, 1);
  ImGui::TableSetupColumn("model", ImGuiTableColumnFlags_WidthFixed, 44);
  ImGui::TableSetupColumn("verdict", ImGuiTableColumnFlags_WidthFixed, 150);
  ImGui::TableSetupColumn("why", ImGuiTableColumnFlags_WidthStretch);
  ImGui::TableHeadersRow();
  auto rows = [&](const std::vector<recognition::FeatureVerdict>& v, const char* prefix) {
    for (const auto& f : v) {
      if (failed_only_ && f.fate == FeatureFate::kMatched) continue;
      ImGui::TableNextRow();
      ImGui::TableSetColumnIndex(0);
      ImGui::Text("%s%d", prefix, f.model_feature);
      ImGui::TableSetColumnIndex(1);
      ImGui::TextColored(fateColor(f.fate), "%s", recognition::featureFateName(f.fate));
      ImGui::TableSetColumnIndex(2);
      ImGui::TextWrapped("%s", f.why.c_str());
    }
  };
  rows(ex.surfaces, "S");
  rows(ex.lines, "L");
  ImGui::EndTable();
}

}  // namespace facet::ui
