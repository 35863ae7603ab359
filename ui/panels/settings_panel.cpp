// The "Settings" panel (ui/panels/settings_panel.h).
#include "ui/panels/settings_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <functional>
#include <vector>

#include "core/params.h"
#include "ui/panels/widgets.h"

namespace facet::ui {

namespace {

const char* const kUnits[] = {"px", "m2", "m", "deg", "s", "nats", "sigmas"};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

// A 0/1 integer parameter is a switch.
bool isSwitch(const ParamSpec& spec) { return spec.integer && spec.min_value == 0 && spec.max_value == 1; }

std::string valueText(const ParamSpec& spec, double v) {
  char b[48];
  if (spec.integer)
    std::snprintf(b, sizeof b, "%d", int(v));
  else
    std::snprintf(b, sizeof b, "%g", v);
  return b;
}

const char* kOpenByDefault[] = {"planes", "lines"};  // what the frame's feature overlay shows

}  // namespace

std::string paramUnit(const std::string& name) {
  const size_t us = name.rfind('_'), dot = name.find('.');
  if (us == std::string::npos || (dot != std::string::npos && us < dot)) return "";
  const std::string suffix = name.substr(us + 1);
  for (const char* u : kUnits)
    if (suffix == u) return suffix == "m2" ? "m\xc2\xb2" : suffix == "deg" ? "\xc2\xb0" : suffix;
  return "";
}

std::string paramLabel(const std::string& name) {
  std::string s = name.substr(name.find('.') + 1);
  if (!paramUnit(name).empty()) s = s.substr(0, s.rfind('_'));
  std::replace(s.begin(), s.end(), '_', ' ');
  return s;
}

void SettingsPanel::draw(StudioModel& model) {
  if (!ImGui::Begin("Settings", nullptr, kTabbedPanelFlags)) {
    ImGui::End();
    return;
  }
  const ParamSet& params = model.params();
  const size_t changed = params.overrides().size();
  ImGui::TextWrapped("%zu of %zu parameters differ from the defaults%s%s", changed, paramSpecs().size(),
                     model.paramsOrigin().empty() ? "" : "; set from ", model.paramsOrigin().c_str());
  ImGui::BeginDisabled(changed == 0);
  if (button("Reset all")) {
    model.resetParams();
    pending_.clear();
    message_ = "every parameter is back to its default";
    failed_ = false;
  }
  tooltip("Every parameter back to the registry's default");
  ImGui::EndDisabled();
  ImGui::SameLine();
  const recognition::Map* map = model.map().map();
  ImGui::BeginDisabled(!map);
  if (button("Use the map's values")) {
    model.resetParams(map->params);
    pending_.clear();
    message_ = "the values " + model.map().path().filename().string() + " was built with (" +
               std::to_string(map->params.size()) + " stored)";
    failed_ = false;
  }
  tooltip(
      map ? "The values the open map was built with (the rest at their defaults), so frames are processed "
            "the way its local models were"
          : "Open a map first (Map panel)");
  ImGui::EndDisabled();
  if (!message_.empty()) {
    if (failed_)
      errorText(message_);
    else
      ImGui::TextColored(dimTextColor(), "%s", message_.c_str());
  }
  ImGui::SetNextItemWidth(-1);
  inputTextWithHint("##filter", "filter: name or description", &filter_);

  std::vector<std::string> groups;
  for (const ParamSpec& spec : paramSpecs())
    if (std::find(groups.begin(), groups.end(), spec.group()) == groups.end()) groups.push_back(spec.group());
  for (const std::string& g : groups) drawGroup(model, g);
  ImGui::End();
}

void SettingsPanel::drawGroup(StudioModel& model, const std::string& group) {
  const std::string needle = lower(filter_);
  std::vector<const ParamSpec*> specs;
  size_t changed = 0;
  for (const ParamSpec& spec : paramSpecs()) {
    if (spec.group() != group) continue;
    if (!needle.empty() && lower(spec.name).find(needle) == std::string::npos &&
        lower(spec.description).find(needle) == std::string::npos)
      continue;
    specs.push_back(&spec);
    if (model.params().overrides().count(spec.name)) ++changed;
  }
  if (specs.empty()) return;
  const std::string header = group + " (" + std::to_string(specs.size()) +
                             (changed ? ", " + std::to_string(changed) + " changed" : "") + ")###" + group;
  ImGuiTreeNodeFlags flags = 0;
  for (const char* g : kOpenByDefault)
    if (group == g) flags |= ImGuiTreeNodeFlags_DefaultOpen;
  if (!needle.empty()) ImGui::SetNextItemOpen(true);  // show what the filter found
  if (!collapsingHeader(header.c_str(), flags)) return;

  std::function<void()> command;  // applied after the table, so the rows drawn stay consistent
  ImGui::PushID(group.c_str());
  if (ImGui::BeginTable("##params", 4, ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_RowBg)) {
    // The value column fits a number; the name takes the rest (its full
    // name and description are in the tooltip when it is cut).
    const float pad = 2 * ImGui::GetStyle().FramePadding.x;
    ImGui::TableSetupColumn("name", ImGuiTableColumnFlags_WidthStretch);
    ImGui::TableSetupColumn("value", ImGuiTableColumnFlags_WidthFixed,
                            ImGui::CalcTextSize("0.000000").x + pad);
    ImGui::TableSetupColumn("unit", ImGuiTableColumnFlags_WidthFixed, ImGui::CalcTextSize("sigmas").x);
    ImGui::TableSetupColumn("reset", ImGuiTableColumnFlags_WidthFixed, ImGui::CalcTextSize("reset").x + pad);
    for (const ParamSpec* spec : specs) {
      const std::string& name = spec->name;
      const double current = model.params().get(name);
      const bool is_changed = current != spec->default_value;
      const std::string help =
          name + "\n" + spec->description + "\nrange " + valueText(*spec, spec->min_value) + " .. " +
          valueText(*spec, spec->max_value) + ", default " + valueText(*spec, spec->default_value);
      ImGui::PushID(name.c_str());
      ImGui::TableNextRow();
      ImGui::TableSetColumnIndex(0);
      ImGui::AlignTextToFramePadding();
      // Wrapped, not cut: "covariance inflation" needs two lines in a 330 px column.
      if (is_changed) ImGui::PushStyleColor(ImGuiCol_Text, accentColor());
      ImGui::TextWrapped("%s", paramLabel(name).c_str());
      if (is_changed) ImGui::PopStyleColor();
      tooltip(help.c_str());
      ImGui::TableSetColumnIndex(1);
      ImGui::SetNextItemWidth(-1);
      auto apply = [this, &model, name](double v) {
        std::string error;
        if (model.setParam(name, v, &error)) {
          message_ = "";
          failed_ = false;
        } else {
          message_ = error;
          failed_ = true;
        }
      };
      if (isSwitch(*spec)) {
        bool on = current != 0;
        if (checkbox(("on##" + name).c_str(), &on)) command = [apply, on] { apply(on ? 1 : 0); };
      } else {
        const auto it = pending_.find(name);
        if (spec->integer) {
          int v = int(it != pending_.end() ? it->second : current);
          if (inputInt("##v", &v, 0, 0)) pending_[name] = v;
        } else {
          double v = it != pending_.end() ? it->second : current;
          if (inputDouble("##v", &v, 0, 0, "%.6g")) pending_[name] = v;
        }
        // Applied when the field is left (or Enter): a half-typed number is
        // often out of range and must not be refused keystroke by keystroke.
        if (ImGui::IsItemDeactivated()) {
          const auto p = pending_.find(name);
          if (p != pending_.end()) {
            const double v = p->second;
            pending_.erase(p);
            command = [apply, v] { apply(v); };
          }
        }
      }
      tooltip(help.c_str());
      ImGui::TableSetColumnIndex(2);
      ImGui::AlignTextToFramePadding();
      ImGui::TextColored(dimTextColor(), "%s", paramUnit(name).c_str());
      ImGui::TableSetColumnIndex(3);
      if (is_changed) {
        if (smallButton(("reset##" + name).c_str())) command = [apply, d = spec->default_value] { apply(d); };
        const std::string back = "Back to the default, " + valueText(*spec, spec->default_value);
        tooltip(back.c_str());
      }
      ImGui::PopID();
    }
    ImGui::EndTable();
  }
  ImGui::PopID();
  if (command) command();
}

}  // namespace facet::ui
