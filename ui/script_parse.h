// Scripted input for Facet Studio: `facet-studio --script FILE` drives the
// real UI (headless through EGL, or the window under Xvfb) with the mouse
// and keyboard events a person would make, one command per line:
//
//   # a comment                       blank lines are ignored too
//   open-recording PATH [CALIBRATION] what --calibration does, for scripts
//   open-map PATH
//   frame N                           show frame N (0-based)
//   tab NAME                          Recording|Map|Builder|Settings|Frame|Localise
//   click TARGET [FX [FY]]            a widget by name: "Window/label" or a
//                                     label unique on screen (ui/script_targets.h),
//                                     at fractions FX, FY of its box (default 0.5:
//                                     the centre; 0.75 hits the second of two fields)
//   double-click TARGET [FX [FY]]
//   click-at X Y                      display pixels
//   drag X0 Y0 X1 Y1 [FRAMES] [right] move with a button held
//   wheel X Y STEPS                   mouse wheel at a point (+ zooms in)
//   key NAME [ctrl] [shift]           Left Right Up Down Space Enter Escape Tab
//                                     PageUp PageDown Home End Delete Backspace F1
//                                     LeftBracket RightBracket
//                                     or a letter A-Z
//   type "TEXT"                       characters into the focused text field
//   wait N                            draw N UI frames
//   wait-jobs [SECONDS]               until the background job ended (default 600 s)
//   screenshot PATH                   the whole UI of the current frame as a PNG
//   measure begin | measure end       frame-time statistics of the frames between
//   quit
//
// Quoted arguments ("Map/Save as") may contain spaces; \" is a quote. A
// script is parsed completely before it runs, so a typo fails at once with
// its line number. Parsing needs nothing of ImGui or GL (it is fuzzed on its own);
// ui/studio_script.h runs the commands.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace facet::ui {

struct ScriptCommand {
  int line = 0;                   // 1-based, for messages
  std::string verb;               // "click", ...
  std::vector<std::string> args;  // unquoted
};

// Throws InputError naming the file and line for unknown verbs, wrong
// argument counts, bad numbers or unterminated quotes.
std::vector<ScriptCommand> parseScript(const std::string& text, const std::filesystem::path& file);
std::vector<ScriptCommand> loadScript(const std::filesystem::path& file);

// The GLFW key code (the studio's key numbering) of a script key name, -1 if unknown.
int scriptKeyCode(const std::string& name);

// A script's number: the whole word, finite (a denormal such as 55e-325 is
// read as what it is, not an error). False when it is not a number.
bool parseScriptNumber(const std::string& word, double* out);

}  // namespace facet::ui
