// `facet-studio`: the desktop GUI. Parses the command line, opens the
// recording given on it into the studio model and runs the studio
// (ui/studio_app.h). A recording that cannot be opened is not fatal: the
// error is shown in the recording panel (and printed), and the user can
// type another path. The same holds for the map given with --map (shown in
// the map panel).
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <regex>

#include "core/error.h"
#include "render/gl_context.h"
#include "ui/studio_app.h"
#include "ui/studio_layout_file.h"
#include "ui/studio_model.h"

namespace {

// "1280x800" -> width, height; false when malformed.
bool parseSize(const std::string& text, int* width, int* height) {
  static const std::regex re(R"(^\s*(\d{2,5})\s*[xX]\s*(\d{2,5})\s*$)");
  std::smatch m;
  if (!std::regex_match(text, m, re)) return false;
  *width = std::stoi(m[1]);
  *height = std::stoi(m[2]);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  // glibc's heap trimming is costly under llvmpipe (see docs/platform facts).
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);

  std::string recording_path, calibration_path, map_path, size_text = "1280x800";
  facet::RecordingOptions rec_options;
  facet::ui::StudioOptions studio;
  long start_frame = 0;
  bool play = false;
  bool size_given = false;

  std::string formats = "auto";
  for (const auto& f : facet::recordingFormats()) formats += ", " + f;
  std::string backends;
  for (const auto& b : facet::render::glBackends()) backends += (backends.empty() ? "" : ", ") + b;

  CLI::App app{
      "Facet Studio: build and annotate maps of local models from RGB-D recordings (Builder, Map, "
      "Settings tabs), inspect a frame's planes and lines (Frame), debug recognition - ranked "
      "hypotheses, likelihood terms, matched segments, descriptor similarity, ground truth (Localise) - "
      "and see the map or a hypothesis in 3-D.\nKeys: F1 help, Left/Right step a frame, Space play/pause, "
      "[ ] previous/next hypothesis, Ctrl+Z / Ctrl+Y undo / redo a map edit, Esc or Ctrl+Q quit; in the "
      "3-D view drag to orbit, right-drag to pan, wheel to zoom, click to pick a feature.\n"
      "Headless: --headless --script FILE [--screenshot OUT.png] (scripts: ui/script_parse.h, "
      "assets/scripts/).\nExit codes: 0 ok, "
      "1 internal error, 2 bad command line, 3 bad input data, 4 rendering unavailable."};
  app.set_version_flag("--version", "facet-studio 0.1.0");
  app.add_option("recording", recording_path, "Recording folder (or a single depth image file) to open");
  app.add_option("--backend", studio.backend,
                 "Render backend: window (GLFW) or egl (headless, needs --frames or --script)")
      ->check(CLI::IsMember(facet::render::glBackends()))
      ->default_val("window");
  app.add_option("--format", rec_options.format, "Recording format: " + formats)->default_val("auto");
  app.add_option("--calibration", calibration_path,
                 "Calibration JSON applied over the recording's own intrinsics (e.g. "
                 "assets/calibration/7scenes-kinect.json registers 7-Scenes colour onto depth)");
  app.add_option("--frames", studio.frames,
                 "Run this many UI frames, then exit (0 = until the window closes)")
      ->check(CLI::NonNegativeNumber)
      ->default_val(0);
  app.add_option("--screenshot", studio.screenshot,
                 "After the last frame, save the whole window as this PNG");
  app.add_option("--size", size_text, "Window (or headless image) size in pixels, WxH")
      ->default_val("1280x800");
  app.add_option("--frame", start_frame, "Frame to show first (0-based)")->check(CLI::NonNegativeNumber);
  app.add_flag("--play", play, "Start playing");
  app.add_option("--map", map_path, "Map database (.facetmap) to open in the map editor panel");
  std::string script_path;
  app.add_option("--script", script_path,
                 "Drive the UI with scripted input from this file (clicks on widgets by name, keys, "
                 "waits, screenshots; see ui/studio_script.h); the studio exits when it ends. "
                 "With --backend egl no --frames is needed");
  std::string layout_path;
  bool no_layout = false;
  app.add_option("--layout", layout_path,
                 "Layout file (window size, open tabs) read at start and written at exit; default "
                 "$XDG_CONFIG_HOME/facet/studio-layout.ini or ~/.config/facet/studio-layout.ini, window backend only");
  app.add_flag("--no-layout", no_layout, "Neither read nor write the saved layout (reproducible runs)");
  bool headless = false;
  app.add_flag("--headless", headless, "Run without a window, through EGL (same as --backend egl)");
  try {
    app.parse(argc, argv);
    if (!parseSize(size_text, &studio.width_px, &studio.height_px))
      throw CLI::ValidationError("--size", "'" + size_text + "' is not WxH (e.g. 1280x800)");
    if (headless) studio.backend = "egl";
    if (!script_path.empty()) {
      studio.script_file = script_path;
      try {
        studio.script = facet::ui::loadScript(script_path);
      } catch (const facet::InputError& e) {
        std::cerr << "facet-studio: " << e.what() << "\n";
        return facet::kExitBadInput;
      }
      if (studio.script.empty()) {
        std::cerr << "facet-studio: " << script_path << ": the script has no commands\n";
        return facet::kExitBadInput;
      }
    }
    studio.check();
    size_given = app.count("--size") > 0;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return facet::kExitUsage;
  } catch (const std::invalid_argument& e) {
    std::cerr << "facet-studio: " << e.what() << "\n";
    return facet::kExitUsage;
  }

  facet::ui::StudioModel model;

  // The saved layout: by default only for the window (headless runs and
  // scripts stay reproducible); the command line wins over it.
  const bool use_layout = !no_layout && (studio.backend == "window" || !layout_path.empty());
  const std::filesystem::path layout_file = layout_path.empty() ? facet::ui::defaultLayoutPath() : std::filesystem::path(layout_path);
  facet::ui::StudioLayout layout;
  if (use_layout) {
    std::string warning;
    if (!facet::ui::loadLayout(layout_file, &layout, &warning)) std::cerr << "facet-studio: " << warning << "\n";
    if (!size_given) studio.width_px = layout.width_px, studio.height_px = layout.height_px;
    model.view().left = layout.left;
    model.view().right = layout.right;
    model.view().help_open = !layout.help_seen && studio.script.empty();
  }
  if (!recording_path.empty()) {
    if (!calibration_path.empty()) rec_options.calibration_file = calibration_path;
    if (!model.openRecording(recording_path, rec_options)) {
      // Shown in the recording panel too; printed for scripts and --frames runs.
      std::cerr << "facet-studio: " << model.openError() << "\n";
    } else {
      if (start_frame >= long(model.frameCount()))
        std::cerr << "facet-studio: --frame " << start_frame << " is past the last frame ("
                  << model.frameCount() - 1 << "); showing the last one\n";
      model.setFrame(start_frame);
      if (!model.frameError().empty()) std::cerr << "facet-studio: " << model.frameError() << "\n";
      model.setPlaying(play);
    }
  }

  // Not fatal either: the map panel shows the message and takes another path.
  if (!map_path.empty()) {
    model.view().left = facet::ui::LeftPanel::Map;
    if (!model.map().openMap(map_path)) std::cerr << "facet-studio: " << model.map().lastMessage() << "\n";
  }

  try {
    const facet::ui::StudioRunResult r = facet::ui::runStudio(model, studio);
    if (use_layout) {
      if (r.window_width_px > 0) layout.width_px = r.window_width_px, layout.height_px = r.window_height_px;
      layout.left = model.view().left;
      layout.right = model.view().right;
      layout.help_seen = true;
      std::string error;
      if (!facet::ui::saveLayout(layout_file, layout, &error))
        std::cerr << "facet-studio: the layout was not saved: " << error << "\n";
    }
    for (const auto& m : r.measurements)
      std::fprintf(stderr,
                   "facet-studio: measured %d frames: %.1f frames/s (frame time mean %.1f ms, median %.1f, "
                   "p90 %.1f, max %.1f)\n",
                   m.frames, m.fps(), m.mean_ms, m.median_ms, m.p90_ms, m.max_ms);
    if (!r.script_error.empty()) {
      std::cerr << "facet-studio: script stopped: " << r.script_error << "\n";
      return facet::kExitBadInput;
    }
    if (studio.frames > 0 || !studio.script.empty()) {
      std::fprintf(stderr,
                   "facet-studio: %d frames in %.2f s (%.1f frames/s, %zu 3-D redraws) with %s (%s)%s%s\n",
                   r.frames_rendered, r.seconds, r.fps(), r.scenes_drawn, studio.backend.c_str(),
                   r.gl_description.c_str(), studio.screenshot.empty() ? "" : " -> ",
                   studio.screenshot.string().c_str());
    }
  } catch (const facet::render::RenderUnavailable& e) {
    std::cerr << "facet-studio: rendering unavailable: " << e.what() << "\n";
    if (studio.backend == "window")
      std::cerr << "  without a display: add --backend egl --frames N (headless), or run under xvfb-run -a\n";
    return facet::kExitUnavailable;
  } catch (const facet::InputError& e) {
    std::cerr << "facet-studio: " << e.what() << "\n";
    return facet::kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "facet-studio: " << e.what() << "\n";
    return facet::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "facet-studio: internal error: " << e.what() << "\n";
    return facet::kExitInternal;
  }
  return facet::kExitOk;
}
