#include "ui/studio_app.h"

// [SECTION] includes: GL first (libepoxy must precede any other GL header).
#include "render/gl.h"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "core/error.h"
#include "render/gl_context.h"
#include "render/offscreen_target.h"
#include "ui/panels/builder_panel.h"
#include "ui/panels/frame_panel.h"
#include "ui/panels/help_overlay.h"
#include "ui/panels/localise_panel.h"
#include "ui/panels/map_panel.h"
#include "ui/panels/recording_panel.h"
#include "ui/panels/settings_panel.h"
#include "ui/panels/status_bar.h"
#include "ui/panels/viewport_panel.h"
#include "ui/panels/widgets.h"
#include "ui/script_targets.h"

namespace facet::ui {

using Clock = std::chrono::steady_clock;

void StudioOptions::check() const {
  if (width_px < 320 || height_px < 240 || width_px > 8192 || height_px > 8192)
    throw std::invalid_argument("--size " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                                " is out of range (320x240 .. 8192x8192)");
  if (frames < 0) throw std::invalid_argument("--frames must be >= 0");
  if (backend == "egl" && frames == 0 && script.empty())
    throw std::invalid_argument("the egl backend has no window to close: give --frames N or --script FILE");
}

namespace {

// [SECTION] look: a dark theme with the amber of the drawn camera frustum as accent.
void applyTheme() {
  ImGui::StyleColorsDark();
  ImGuiStyle& s = ImGui::GetStyle();
  s.WindowRounding = 0.f;  // tiled panels
  s.FrameRounding = 3.f;
  s.GrabRounding = 3.f;
  s.WindowBorderSize = 1.f;
  s.WindowPadding = ImVec2(10, 8);
  s.FramePadding = ImVec2(7, 4);
  s.ItemSpacing = ImVec2(8, 6);
  s.CellPadding = ImVec2(4, 3);
  s.ScrollbarSize = 12.f;
  s.WindowTitleAlign = ImVec2(0.f, 0.5f);
  ImVec4* c = s.Colors;
  const ImVec4 accent(1.00f, 0.78f, 0.16f, 1.f);
  c[ImGuiCol_WindowBg] = ImVec4(0.095f, 0.10f, 0.12f, 1.f);
  c[ImGuiCol_Border] = ImVec4(0.20f, 0.22f, 0.26f, 1.f);
  c[ImGuiCol_TitleBg] = ImVec4(0.13f, 0.14f, 0.17f, 1.f);
  c[ImGuiCol_TitleBgActive] = ImVec4(0.16f, 0.18f, 0.22f, 1.f);
  c[ImGuiCol_FrameBg] = ImVec4(0.16f, 0.17f, 0.21f, 1.f);
  c[ImGuiCol_FrameBgHovered] = ImVec4(0.22f, 0.24f, 0.29f, 1.f);
  c[ImGuiCol_FrameBgActive] = ImVec4(0.26f, 0.28f, 0.34f, 1.f);
  c[ImGuiCol_Button] = ImVec4(0.22f, 0.24f, 0.29f, 1.f);
  c[ImGuiCol_ButtonHovered] = ImVec4(0.31f, 0.34f, 0.41f, 1.f);
  c[ImGuiCol_ButtonActive] = ImVec4(0.55f, 0.43f, 0.10f, 1.f);
  c[ImGuiCol_SliderGrab] = accent;
  c[ImGuiCol_SliderGrabActive] = ImVec4(1.f, 0.88f, 0.45f, 1.f);
  c[ImGuiCol_CheckMark] = accent;
  c[ImGuiCol_Header] = ImVec4(0.22f, 0.24f, 0.29f, 1.f);
  c[ImGuiCol_HeaderHovered] = ImVec4(0.31f, 0.34f, 0.41f, 1.f);
  c[ImGuiCol_HeaderActive] = ImVec4(0.55f, 0.43f, 0.10f, 1.f);
  c[ImGuiCol_Separator] = c[ImGuiCol_Border];
  c[ImGuiCol_TextSelectedBg] = ImVec4(0.55f, 0.43f, 0.10f, 0.6f);

  // ImGui's built-in 13 px bitmap font is hard to read at 1280x800; DejaVu
  // Sans (fonts-dejavu-core, on nearly every Debian) is used when present.
  ImGuiIO& io = ImGui::GetIO();
  for (const char* path :
       {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf"}) {
    std::error_code ec;
    if (std::filesystem::exists(path, ec) && io.Fonts->AddFontFromFileTTF(path, 15.f)) return;
  }
  io.Fonts->AddFontDefault();
}

// [SECTION] layout: the left column is a tab strip (Recording, Map,
// Builder, Settings) over the chosen panel; the right side is a tab strip
// (Frame, Localise) over the chosen view, and the 3-D view below takes the
// rest; the status bar runs along the bottom. The localisation debugger
// needs more height than the frame images, so its tile is taller.
struct Tile {
  ImVec2 pos, size;
};
struct Layout {
  Tile left_tabs, left, right_tabs, right, viewport, status;
};

Layout tileDisplay(ImVec2 display, RightPanel right) {
  const float status_h = ImGui::GetTextLineHeight() + 8.f;
  const float body_h = std::max(100.f, display.y - status_h);
  const float left_w = std::min(display.x * 0.5f, std::clamp(display.x * 0.26f, 300.f, 400.f));
  const float right_w = display.x - left_w;
  const float tabs_h = ImGui::GetFrameHeight() + 10.f;
  const float upper_h = right == RightPanel::Localise ? std::clamp(body_h * 0.56f, 260.f, body_h - 160.f)
                                                      : std::clamp(body_h * 0.38f, 190.f, 380.f);
  Layout l;
  l.left_tabs = {ImVec2(0, 0), ImVec2(left_w, tabs_h)};
  l.left = {ImVec2(0, tabs_h), ImVec2(left_w, body_h - tabs_h)};
  l.right_tabs = {ImVec2(left_w, 0), ImVec2(right_w, tabs_h)};
  l.right = {ImVec2(left_w, tabs_h), ImVec2(right_w, upper_h - tabs_h)};
  l.viewport = {ImVec2(left_w, upper_h), ImVec2(right_w, body_h - upper_h)};
  l.status = {ImVec2(0, body_h), ImVec2(display.x, status_h)};
  return l;
}

// A borderless strip holding one tab bar; `labels` in enum order.
// `*shown` is the tab that was visible in the last frame: while the model's
// choice differs from it (a script, a shortcut or the saved layout changed
// it), that tab is forced; otherwise the visible tab is the user's choice.
template <class E, size_t N>
void drawTabStrip(const char* id, const char* const (&labels)[N], E* current, int* shown) {
  constexpr ImGuiWindowFlags flags = kTiledPanelFlags | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar;
  const bool forced = int(*current) != *shown;
  int visible = -1;
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(6, 6));
  if (ImGui::Begin(id, nullptr, flags) && ImGui::BeginTabBar("tabs")) {
    for (size_t i = 0; i < N; ++i) {
      const ImGuiTabItemFlags f = forced && size_t(*current) == i ? ImGuiTabItemFlags_SetSelected : 0;
      if (beginTabItem(labels[i], nullptr, f)) {
        visible = int(i);
        ImGui::EndTabItem();
      }
    }
    ImGui::EndTabBar();
  }
  ImGui::End();
  ImGui::PopStyleVar();
  if (!forced && visible >= 0) *current = E(visible);
  *shown = visible;
}

void placeNext(const Tile& t) {
  ImGui::SetNextWindowPos(t.pos, ImGuiCond_Always);
  ImGui::SetNextWindowSize(t.size, ImGuiCond_Always);
}

// [SECTION] the session: everything that lives inside one GL context, in
// the order it must be torn down (members are destroyed bottom-up, and the
// context itself outlives the session).
struct ImGuiContextScope {
  ImGuiContextScope() {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
  }
  ~ImGuiContextScope() { ImGui::DestroyContext(); }
};
struct GlfwBackendScope {
  explicit GlfwBackendScope(GLFWwindow* w) : active(w != nullptr) {
    if (active && !ImGui_ImplGlfw_InitForOpenGL(w, true))
      throw render::RenderUnavailable("ImGui's GLFW backend did not start");
  }
  ~GlfwBackendScope() {
    if (active) ImGui_ImplGlfw_Shutdown();
  }
  bool active;
};
struct OpenGl3BackendScope {
  OpenGl3BackendScope() {
    if (!ImGui_ImplOpenGL3_Init("#version 330"))
      throw render::RenderUnavailable("ImGui's OpenGL3 renderer did not start (needs GL 3.3)");
  }
  ~OpenGl3BackendScope() { ImGui_ImplOpenGL3_Shutdown(); }
};

class Session {
 public:
  Session(StudioModel& model, const StudioOptions& options, render::GlContext& ctx)
      : model_(model), options_(options), ctx_(ctx), window_(ctx.window()), imgui_(), glfw_(window_) {
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // the layout is computed, and runs stay reproducible
    if (!window_) {
      // Headless has no platform backend: the same key numbering as the GLFW
      // backend's, so shortcuts and scripted keys work alike in both.
      const std::pair<ImGuiKey, int> keys[] = {
          {ImGuiKey_Tab, GLFW_KEY_TAB},          {ImGuiKey_LeftArrow, GLFW_KEY_LEFT},
          {ImGuiKey_RightArrow, GLFW_KEY_RIGHT}, {ImGuiKey_UpArrow, GLFW_KEY_UP},
          {ImGuiKey_DownArrow, GLFW_KEY_DOWN},   {ImGuiKey_PageUp, GLFW_KEY_PAGE_UP},
          {ImGuiKey_PageDown, GLFW_KEY_PAGE_DOWN}, {ImGuiKey_Home, GLFW_KEY_HOME},
          {ImGuiKey_End, GLFW_KEY_END},          {ImGuiKey_Delete, GLFW_KEY_DELETE},
          {ImGuiKey_Backspace, GLFW_KEY_BACKSPACE}, {ImGuiKey_Space, GLFW_KEY_SPACE},
          {ImGuiKey_Enter, GLFW_KEY_ENTER},      {ImGuiKey_Escape, GLFW_KEY_ESCAPE},
          {ImGuiKey_A, GLFW_KEY_A},              {ImGuiKey_C, GLFW_KEY_C},
          {ImGuiKey_V, GLFW_KEY_V},              {ImGuiKey_X, GLFW_KEY_X},
          {ImGuiKey_Y, GLFW_KEY_Y},              {ImGuiKey_Z, GLFW_KEY_Z},
      };
      for (const auto& [key, code] : keys) io.KeyMap[key] = code;
    }
    if (!options.script.empty()) script_ = std::make_unique<ScriptRunner>(options.script, options.script_file);
    applyTheme();
    gl3_ = std::make_unique<OpenGl3BackendScope>();
    if (!window_) ui_target_ = std::make_unique<render::OffscreenTarget>(options.width_px, options.height_px);
    recording_panel_ = std::make_unique<RecordingPanel>();
    map_panel_ = std::make_unique<MapPanel>();
    builder_panel_ = std::make_unique<BuilderPanel>();
    settings_panel_ = std::make_unique<SettingsPanel>();
    frame_panel_ = std::make_unique<FramePanel>();
    localise_panel_ = std::make_unique<LocalisePanel>();
    viewport_panel_ = std::make_unique<ViewportPanel>();
    status_.backend = ctx.backend();
    status_.gl_description = ctx.describe();
  }
  ~Session() {
    // GL objects first, then ImGui's renderer, while the context is current.
    try {
      ctx_.makeCurrent();
    } catch (const std::exception&) {
      // A lost context frees its objects with it; nothing better to do here.
    }
    viewport_panel_.reset();
    frame_panel_.reset();
    localise_panel_.reset();
    ui_target_.reset();
    gl3_.reset();
  }

  StudioRunResult run() {
    StudioRunResult result;
    result.gl_description = status_.gl_description;
    const bool capture = options_.capture_last_frame || !options_.screenshot.empty();
    const auto start = Clock::now();
    auto previous = start;
    for (int i = 0;; ++i) {
      bool close = quit_requested_;
      if (window_) {
        waitOrPollEvents();
        close = close || glfwWindowShouldClose(window_);
      }
      const bool last = close || (options_.frames > 0 && i + 1 >= options_.frames) ||
                        (script_ && script_->finished());
      const auto now = Clock::now();
      const double dt_s = std::chrono::duration<double>(now - previous).count();
      previous = now;
      model_.tick(dt_s);

      int fb_w = options_.width_px, fb_h = options_.height_px;
      ImGui_ImplOpenGL3_NewFrame();
      if (window_) {
        ImGui_ImplGlfw_NewFrame();
        glfwGetFramebufferSize(window_, &fb_w, &fb_h);
      } else {
        ImGuiIO& io = ImGui::GetIO();
        io.DisplaySize = ImVec2(float(fb_w), float(fb_h));
        io.DeltaTime = float(std::max(dt_s, 1e-4));  // ImGui asserts on a zero step
      }
      if (script_) script_->beforeFrame(ImGui::GetIO(), model_);
      ImGui::NewFrame();
      beginScriptTargetFrame();
      model_.jobs().poll();
      model_.sync();
      // "Results recomputed on change": after a settings or map edit the shown
      // localisation is rerun, whichever tab is open (the 3-D view shows it too).
      model_.localize().update(model_);
      if (model_.localize().needsRerun(model_)) model_.localize().rerun(model_);
      followHypothesis();
      handleShortcuts();
      drawPanels();
      ImGui::Render();

      if (window_)
        render::OffscreenTarget::unbind();
      else
        ui_target_->bind();
      glViewport(0, 0, fb_w, fb_h);
      glDisable(GL_SCISSOR_TEST);
      const ImVec4 bg = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
      glClearColor(bg.x, bg.y, bg.z, 1.f);
      glClear(GL_COLOR_BUFFER_BIT);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      if (script_ && !script_->screenshotRequest().empty()) {
        const std::filesystem::path path = script_->screenshotRequest();
        script_->screenshotTaken();
        if (!cv::imwrite(path.string(), render::readFramebufferBgr(0, 0, fb_w, fb_h)))
          throw InputError(path, "cannot write the screenshot PNG");
      }
      if (last && capture) {
        // The window's back buffer is read before the swap makes it undefined.
        result.last_frame_bgr = render::readFramebufferBgr(0, 0, fb_w, fb_h);
        result.viewport_rect_px = viewport_panel_->imageRect_px();
        result.map_panel_rect_px = map_rect_;
      }
      if (window_)
        glfwSwapBuffers(window_);
      else
        glFinish();  // count the frame's real cost in the headless frame rate
      // Work per frame without the idle wait: what the status bar reports.
      const double work_ms = std::chrono::duration<double, std::milli>(Clock::now() - now).count();
      status_.ui_frame_ms = status_.ui_frame_ms == 0 ? work_ms : 0.8 * status_.ui_frame_ms + 0.2 * work_ms;
      if (script_) script_->afterFrame(work_ms);
      ++result.frames_rendered;
      if (last) break;
    }
    if (!window_) render::OffscreenTarget::unbind();
    if (window_) glfwGetWindowSize(window_, &result.window_width_px, &result.window_height_px);
    result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    result.scenes_drawn = viewport_panel_->scenesDrawn();
    if (script_) {
      result.script_error = script_->error();
      result.measurements = script_->measurements();
      result.script_log = script_->log();
    }
    if (!options_.screenshot.empty() && !cv::imwrite(options_.screenshot.string(), result.last_frame_bgr))
      throw InputError(options_.screenshot, "cannot write the screenshot PNG");
    return result;
  }

 private:
  // An idle studio waits for input instead of redrawing: on llvmpipe a UI
  // frame costs a few ms of CPU, and the machine is shared. After an event a
  // few frames are drawn back to back, because ImGui settles some state
  // (hover, table widths, released clicks) one frame late.
  void waitOrPollEvents() {
    const bool may_idle = options_.frames == 0 && !script_ && !model_.playing() && burst_frames_ == 0;
    if (!may_idle) {
      glfwPollEvents();
      if (burst_frames_ > 0) --burst_frames_;
      return;
    }
    // Still redraw now and then (text cursor blink); 10 times a second while a
    // background job runs, for its progress bar, without taking its CPU.
    const double timeout_s = model_.jobs().busy() ? 0.1 : 0.5;
    const auto t0 = Clock::now();
    glfwWaitEventsTimeout(timeout_s);
    if (std::chrono::duration<double>(Clock::now() - t0).count() < timeout_s * 0.95) burst_frames_ = 3;
  }

  // The 3-D view shows the localisation debugger's selected hypothesis: the
  // pointers stay valid while the result is shown (the outcome is immutable
  // and owns its map snapshot), and a new result or selection changes the
  // version. A new result switches the view to Hypothesis mode once; the
  // operator may switch back.
  void followHypothesis() {
    const StudioLocalize& loc = model_.localize();
    if (loc.version() == followed_localize_version_) return;
    followed_localize_version_ = loc.version();
    SceneView& scene = model_.view().scene;
    HypothesisView& hv = scene.hypothesis;
    const recognition::Hypothesis* h = loc.selectedHypothesis();
    const recognition::Map* map = loc.resultMap();
    if (!h || !map || h->model < 0 || size_t(h->model) >= map->models.size()) {
      hv = HypothesisView{};
      hv.version = loc.version();
      if (scene.mode == SceneMode::Hypothesis) scene.mode = model_.map().hasMap() ? SceneMode::Map : SceneMode::Frame;
      return;
    }
    hv.model = &map->models[size_t(h->model)];
    hv.query = loc.query();
    hv.h = h;
    hv.camera = map->camera;
    hv.version = loc.version();
    if (loc.outcome() != followed_outcome_) {
      followed_outcome_ = loc.outcome();
      scene.mode = SceneMode::Hypothesis;
    }
  }

  void handleShortcuts() {
    const ImGuiIO& io = ImGui::GetIO();
    if (io.WantTextInput) return;  // typing a path: the keys are text
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_LeftArrow))) model_.step(-1);
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_RightArrow))) model_.step(+1);
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Space), false)) model_.togglePlay();
    if (ImGui::IsKeyPressed(GLFW_KEY_F1, false)) model_.view().help_open = !model_.view().help_open;
    // Esc closes the help first; only without it does Esc quit.
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape), false)) {
      if (model_.view().help_open)
        model_.view().help_open = false;
      else
        quit_requested_ = true;
    }
    // ImGui 1.86 names no letter keys but Ctrl shortcuts; its GLFW backend indexes
    // KeysDown by GLFW key code, which is the ASCII letter.
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Q, false)) quit_requested_ = true;
    // Undo and redo of map edits; only here, with no text field active, so
    // Ctrl+Z in a field still undoes typing there.
    if (io.KeyCtrl && model_.map().hasMap()) {
      const bool z = ImGui::IsKeyPressed(GLFW_KEY_Z, true), y = ImGui::IsKeyPressed(GLFW_KEY_Y, true);
      if (z && !io.KeyShift) model_.map().undo();
      if (y || (z && io.KeyShift)) model_.map().redo();
    }
  }

  void drawPanels() {
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    StudioView& view = model_.view();
    const Layout layout = tileDisplay(display, view.right);
    static const char* const kLeft[] = {"Recording", "Map", "Builder", "Settings"};
    static const char* const kRight[] = {"Frame", "Localise"};
    placeNext(layout.left_tabs);
    drawTabStrip("##left tabs", kLeft, &view.left, &left_shown_);
    placeNext(layout.left);
    switch (view.left) {
      case LeftPanel::Recording: recording_panel_->draw(model_); break;
      case LeftPanel::Map: map_panel_->draw(model_); break;
      case LeftPanel::Builder: builder_panel_->draw(model_); break;
      case LeftPanel::Settings: settings_panel_->draw(model_); break;
    }
    map_rect_ = view.left == LeftPanel::Map ? cv::Rect(int(layout.left.pos.x), int(layout.left.pos.y),
                                                       int(layout.left.size.x), int(layout.left.size.y))
                                            : cv::Rect();
    placeNext(layout.right_tabs);
    drawTabStrip("##right tabs", kRight, &view.right, &right_shown_);
    placeNext(layout.right);
    switch (view.right) {
      case RightPanel::Frame: frame_panel_->draw(model_); break;
      case RightPanel::Localise: localise_panel_->draw(model_); break;
    }
    placeNext(layout.viewport);
    viewport_panel_->draw(model_);
    status_.scene_draw_ms = viewport_panel_->lastSceneDrawMs();
    placeNext(layout.status);
    drawStatusBar(model_, status_);
    drawHelpOverlay(model_);
  }

  StudioModel& model_;
  const StudioOptions& options_;
  render::GlContext& ctx_;
  GLFWwindow* window_;
  bool quit_requested_ = false;
  int burst_frames_ = 0;  // frames to draw without waiting for input
  int left_shown_ = -1, right_shown_ = -1;
  uint64_t followed_localize_version_ = 0;       // followHypothesis()
  const LocalizeOutcome* followed_outcome_ = nullptr;  // tabs visible in the last frame (drawTabStrip)
  StatusInfo status_;
  ImGuiContextScope imgui_;
  GlfwBackendScope glfw_;
  std::unique_ptr<OpenGl3BackendScope> gl3_;
  std::unique_ptr<render::OffscreenTarget> ui_target_;
  std::unique_ptr<ScriptRunner> script_;
  std::unique_ptr<RecordingPanel> recording_panel_;
  std::unique_ptr<MapPanel> map_panel_;
  std::unique_ptr<BuilderPanel> builder_panel_;
  std::unique_ptr<SettingsPanel> settings_panel_;
  cv::Rect map_rect_;  // the map panel's tile in the last frame
  std::unique_ptr<FramePanel> frame_panel_;
  std::unique_ptr<LocalisePanel> localise_panel_;
  std::unique_ptr<ViewportPanel> viewport_panel_;
};

}  // namespace

StudioRunResult runStudio(StudioModel& model, const StudioOptions& options) {
  options.check();
  render::ContextOptions copts;
  copts.width = options.width_px;
  copts.height = options.height_px;
  copts.title = "Facet Studio";
  copts.visible = true;
  copts.vsync = true;
  const std::unique_ptr<render::GlContext> ctx = render::createGlContext(options.backend, copts);
  Session session(model, options, *ctx);  // destroyed (with all GL objects) before ctx
  return session.run();
}

}  // namespace facet::ui
