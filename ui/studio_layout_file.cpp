#include "ui/studio_layout_file.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace facet::ui {

namespace {

const char* const kLeftNames[] = {"recording", "map", "builder", "settings"};
const char* const kRightNames[] = {"frame", "localise"};

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

template <size_t N>
int indexOf(const char* const (&names)[N], const std::string& value) {
  for (size_t i = 0; i < N; ++i)
    if (value == names[i]) return int(i);
  return -1;
}

}  // namespace

std::filesystem::path defaultLayoutPath() {
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg && *xdg)
    return std::filesystem::path(xdg) / "facet" / "studio-layout.ini";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::filesystem::path(home) / ".config" / "facet" / "studio-layout.ini";
  return {};
}

bool parseLayout(const std::string& text, const std::string& source, StudioLayout* layout, std::string* warning) {
  std::istringstream in(text);
  StudioLayout read = *layout;
  std::string line, problems;
  int number = 0;
  auto problem = [&](const std::string& what) {
    problems += (problems.empty() ? "" : "; ") + ("line " + std::to_string(number) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++number;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    const size_t eq = line.find('=');
    if (eq == std::string::npos) {
      problem("not 'key = value'");
      continue;
    }
    const std::string key = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
    if (key == "window_size_px") {
      int w = 0, h = 0;
      char x = 0;
      std::istringstream v(value);
      if ((v >> w >> x >> h) && x == 'x' && w >= 320 && h >= 240 && w <= 8192 && h <= 8192) {
        read.width_px = w;
        read.height_px = h;
      } else {
        problem("window_size_px '" + value + "' is not WxH within 320x240..8192x8192");
      }
    } else if (key == "left_panel") {
      const int i = indexOf(kLeftNames, value);
      if (i < 0)
        problem("left_panel '" + value + "' is not recording, map, builder or settings");
      else
        read.left = LeftPanel(i);
    } else if (key == "right_panel") {
      const int i = indexOf(kRightNames, value);
      if (i < 0)
        problem("right_panel '" + value + "' is not frame or localise");
      else
        read.right = RightPanel(i);
    } else if (key == "help_seen") {
      if (value == "true" || value == "false")
        read.help_seen = value == "true";
      else
        problem("help_seen '" + value + "' is not true or false");
    } else {
      problem("unknown key '" + key + "' (skipped)");
    }
  }
  *layout = read;  // the valid lines are kept even when others were not
  if (!problems.empty() && warning) *warning = source + ": " + problems;
  return problems.empty();
}

bool loadLayout(const std::filesystem::path& path, StudioLayout* layout, std::string* warning) {
  std::error_code ec;
  if (path.empty() || !std::filesystem::exists(path, ec)) return true;
  std::ifstream in(path);
  if (!in || std::filesystem::is_directory(path, ec)) {
    if (warning) *warning = path.string() + ": cannot read the saved layout; using the default one";
    return false;
  }
  std::stringstream text;
  text << in.rdbuf();
  return parseLayout(text.str(), path.string(), layout, warning);
}

bool saveLayout(const std::filesystem::path& path, const StudioLayout& layout, std::string* error) {
  std::error_code ec;
  if (path.empty()) {
    if (error) *error = "no place for the layout file (neither XDG_CONFIG_HOME nor HOME is set)";
    return false;
  }
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << "# Facet Studio's layout, written when the studio closes.\n"
        << "window_size_px = " << layout.width_px << "x" << layout.height_px << "\n"
        << "left_panel = " << kLeftNames[int(layout.left)] << "\n"
        << "right_panel = " << kRightNames[int(layout.right)] << "\n"
        << "help_seen = " << (layout.help_seen ? "true" : "false") << "\n";
    out.flush();
    if (!out) {
      if (error) *error = tmp.string() + ": cannot write the layout";
      std::filesystem::remove(tmp, ec);
      return false;
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    if (error) *error = path.string() + ": " + ec.message();
    std::filesystem::remove(tmp, ec);
    return false;
  }
  return true;
}

}  // namespace facet::ui
