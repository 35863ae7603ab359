#include "ui/studio_script.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "ui/script_targets.h"

namespace facet::ui {

namespace {

double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

const char* const kTabs[] = {"Recording", "Map", "Builder", "Settings", "Frame", "Localise"};

}  // namespace

ScriptRunner::ScriptRunner(std::vector<ScriptCommand> commands, std::filesystem::path file)
    : commands_(std::move(commands)), file_(std::move(file)) {
  done_ = commands_.empty();
}

void ScriptRunner::fail(const std::string& message) {
  const ScriptCommand& c = commands_[std::min(next_, commands_.size() - 1)];
  error_ = file_.string() + ": line " + std::to_string(c.line) + " (" + c.verb + "): " + message;
  done_ = true;
}

void ScriptRunner::beforeFrame(ImGuiIO& io, StudioModel& model) {
  // A key is held for exactly one frame: ImGui sees one press.
  if (pending_key_ >= 0) {
    io.KeysDown[pending_key_] = false;
    io.KeyCtrl = io.KeyShift = false;
    pending_key_ = -1;
  }
  if (!done_) {
    while (!done_ && next_ < commands_.size()) {
      if (!step(io, model)) break;  // the command needs more frames
      ++next_;
      phase_ = 0;
      if (wait_frames_ > 0 || !screenshot_.empty()) break;  // consumed this frame
    }
    if (next_ >= commands_.size()) done_ = true;
  }
  // The scripted pointer replaces the real one (under Xvfb there is none).
  if (mouse_.x >= 0) io.MousePos = mouse_;
  for (int b = 0; b < 3; ++b) io.MouseDown[b] = mouse_down_[b];
}

void ScriptRunner::afterFrame(double frame_ms) {
  if (measuring_) frame_ms_.push_back(frame_ms);
}

ImVec2 ScriptRunner::targetCentre(const std::string& name, float fx, float fy) {
  const ScriptTarget* t = findScriptTarget(name);
  if (!t) return ImVec2(-1, -1);
  return ImVec2(t->min.x + (t->max.x - t->min.x) * fx, t->min.y + (t->max.y - t->min.y) * fy);
}

// One command's work for this frame. Returns true when the command is done
// (the next one may start in the same frame unless this one consumed it by
// setting wait_frames_); false to be called again next frame.
bool ScriptRunner::step(ImGuiIO& io, StudioModel& model) {
  if (wait_frames_ > 0) {
    --wait_frames_;
    return false;
  }
  const ScriptCommand& c = commands_[next_];
  auto num = [&](size_t k) {  // parseScript() checked every number
    double x = 0;
    parseScriptNumber(c.args[k], &x);
    return std::clamp(x, -1e9, 1e9);  // int and float conversions below stay defined
  };
  if (phase_ == 0) log_.push_back(std::to_string(c.line) + " " + c.verb + (c.args.empty() ? "" : " " + c.args[0]));

  if (c.verb == "open-recording") {
    RecordingOptions options;
    if (c.args.size() > 1) options.calibration_file = c.args[1];
    if (!model.openRecording(c.args[0], options)) fail(model.openError());
    wait_frames_ = 2;
    return true;
  }
  if (c.verb == "open-map") {
    if (!model.map().openMap(c.args[0])) fail(model.map().lastMessage());
    wait_frames_ = 2;
    return true;
  }
  if (c.verb == "frame") {
    if (!model.hasRecording()) fail("no recording is open");
    model.setFrame(long(num(0)));
    wait_frames_ = 1;
    return true;
  }
  if (c.verb == "tab") {
    const std::string& t = c.args[0];
    const int i = int(std::find(std::begin(kTabs), std::end(kTabs), t) - std::begin(kTabs));
    if (i < 4)
      model.view().left = LeftPanel(i);
    else
      model.view().right = RightPanel(i - 4);
    wait_frames_ = 2;  // the tab bar selects it one frame later
    return true;
  }
  if (c.verb == "click" || c.verb == "double-click" || c.verb == "click-at") {
    // Where inside the widget (fractions of its box; the centre by default).
    const float fx = c.verb != "click-at" && c.args.size() > 1 ? float(num(1)) : 0.5f;
    const float fy = c.verb != "click-at" && c.args.size() > 2 ? float(num(2)) : 0.5f;
    if (phase_ == 0) {
      ImVec2 at;
      if (c.verb == "click-at") {
        at = ImVec2(float(num(0)), float(num(1)));
      } else {
        at = targetCentre(c.args[0], fx, fy);
        if (at.x < 0) {
          // The widget may appear a frame or two later (a tab just switched).
          if (++retries_ < 10) return false;
          std::string near;
          int shown = 0;
          for (const ScriptTarget& t : scriptTargets()) {
            if (shown++ == 40) {
              near += ", ...";
              break;
            }
            near += (near.empty() ? "" : ", ") + t.name;
          }
          retries_ = 0;
          fail("no widget \"" + c.args[0] + "\" on screen (or its label is ambiguous; on screen: " + near + ")");
          return true;
        }
      }
      retries_ = 0;
      mouse_ = at;
      phase_ = 1;
      return false;  // hover first: ImGui needs the pointer over the item before the press
    }
    if (phase_ == 1 && c.verb != "click-at") {
      // Press only once the target stands still: an edit in the frame before
      // (a message line that wraps, a row added) may have moved it.
      const ImVec2 now = targetCentre(c.args[0], fx, fy);
      if (now.x >= 0 && (std::abs(now.x - mouse_.x) > 0.5f || std::abs(now.y - mouse_.y) > 0.5f) && ++retries_ < 10) {
        mouse_ = now;
        return false;
      }
      retries_ = 0;
    }
    const int presses = c.verb == "double-click" ? 2 : 1;
    if (phase_ <= 2 * presses) {
      mouse_down_[0] = (phase_ % 2) == 1;
      ++phase_;
      return false;
    }
    wait_frames_ = 1;  // let the click take effect before the next command looks
    return true;
  }
  if (c.verb == "drag") {
    int frames = 10;
    int button = 0;
    for (size_t k = 4; k < c.args.size(); ++k) {
      if (c.args[k] == "right")
        button = 1;
      else
        frames = std::max(1, int(num(k)));
    }
    const ImVec2 a(float(num(0)), float(num(1))), b(float(num(2)), float(num(3)));
    if (phase_ == 0) {
      mouse_ = a;
      ++phase_;
      return false;
    }
    if (phase_ == 1) {
      mouse_down_[button] = true;
      ++phase_;
      return false;
    }
    if (phase_ < 2 + frames) {
      const float t = float(phase_ - 1) / float(frames);
      mouse_ = ImVec2(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t);
      ++phase_;
      return false;
    }
    mouse_down_[button] = false;
    wait_frames_ = 1;
    return true;
  }
  if (c.verb == "wheel") {
    if (phase_ == 0) {
      mouse_ = ImVec2(float(num(0)), float(num(1)));
      ++phase_;
      return false;
    }
    io.MouseWheel += float(num(2));
    wait_frames_ = 1;
    return true;
  }
  if (c.verb == "key") {
    pending_key_ = scriptKeyCode(c.args[0]);
    io.KeysDown[pending_key_] = true;
    for (size_t k = 1; k < c.args.size(); ++k) {
      if (c.args[k] == "ctrl") io.KeyCtrl = true;
      if (c.args[k] == "shift") io.KeyShift = true;
    }
    wait_frames_ = 1;
    return true;
  }
  if (c.verb == "type") {
    io.AddInputCharactersUTF8(c.args[0].c_str());
    wait_frames_ = 1;
    return true;
  }
  if (c.verb == "wait") {
    wait_frames_ = std::max(0, int(num(0)));
    return true;
  }
  if (c.verb == "wait-jobs") {
    const double timeout_s = c.args.empty() ? 600.0 : num(0);
    if (phase_ == 0) {
      wait_started_s_ = nowSeconds();
      phase_ = 1;
    }
    if (model.jobs().busy()) {
      if (nowSeconds() - wait_started_s_ > timeout_s) {
        fail("\"" + model.jobs().title() + "\" still running after " + (c.args.empty() ? "600" : c.args[0]) + " s");
        return true;
      }
      return false;
    }
    wait_started_s_ = 0;
    if (model.jobs().finishedCount() > 0 && model.jobs().lastFailed() && !model.jobs().lastCancelled())
      fail(model.jobs().lastMessage());
    wait_frames_ = 1;
    return true;
  }
  if (c.verb == "screenshot") {
    screenshot_ = c.args[0];
    return true;
  }
  if (c.verb == "measure") {
    if (c.args[0] == "begin") {
      frame_ms_.clear();
      measuring_ = true;
    } else {
      measuring_ = false;
      FrameTimeStats s;
      s.frames = int(frame_ms_.size());
      if (s.frames > 0) {
        std::vector<double> v = frame_ms_;
        std::sort(v.begin(), v.end());
        double sum = 0;
        for (double x : v) sum += x;
        s.mean_ms = sum / double(v.size());
        s.median_ms = v[v.size() / 2];
        s.p90_ms = v[std::min(v.size() - 1, size_t(double(v.size()) * 0.9))];
        s.max_ms = v.back();
      }
      measurements_.push_back(s);
    }
    return true;
  }
  if (c.verb == "quit") {
    next_ = commands_.size();
    done_ = true;
    return true;
  }
  fail("unhandled command");
  return true;
}

}  // namespace facet::ui
