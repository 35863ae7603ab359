// The studio's layout kept across restarts: the window size, which panels
// the tab strips show and whether the help overlay was dismissed, in a small
// "key = value" text file ($XDG_CONFIG_HOME/facet/studio-layout.ini, else
// ~/.config/facet/studio-layout.ini). A missing file is the default layout;
// an unreadable or malformed one is reported and ignored, never fatal (a
// layout is not worth refusing to start over). No ImGui and no GL here.
#pragma once

#include <filesystem>
#include <string>

#include "ui/studio_tabs.h"

namespace facet::ui {

struct StudioLayout {
  int width_px = 1280, height_px = 800;
  LeftPanel left = LeftPanel::Recording;
  RightPanel right = RightPanel::Frame;
  bool help_seen = false;  // the first start shows the help overlay
};

// The default place of the layout file ("" when neither XDG_CONFIG_HOME nor HOME is set).
std::filesystem::path defaultLayoutPath();

// Reads `path` into *layout. Returns false (and says why in *warning) when
// the file exists but cannot be used; values it does not know are skipped
// with a warning; a missing file returns true with the defaults.
bool loadLayout(const std::filesystem::path& path, StudioLayout* layout, std::string* warning);
// The same from the file's text; `source` names it in the warning.
bool parseLayout(const std::string& text, const std::string& source, StudioLayout* layout, std::string* warning);
// Writes atomically (PATH.tmp renamed into place), creating the folder.
// Returns false with the reason in *error.
bool saveLayout(const std::filesystem::path& path, const StudioLayout& layout, std::string* error);

}  // namespace facet::ui
