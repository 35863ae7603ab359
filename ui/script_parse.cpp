#include "ui/script_parse.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>  // key codes only: the studio's key map uses GLFW's numbering

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"

namespace facet::ui {

namespace {

// Verb -> {min args, max args}.
const std::map<std::string, std::pair<int, int>>& verbs() {
  static const std::map<std::string, std::pair<int, int>> v = {
      {"open-recording", {1, 2}}, {"open-map", {1, 1}}, {"frame", {1, 1}},      {"tab", {1, 1}},
      {"click", {1, 3}},          {"double-click", {1, 3}}, {"click-at", {2, 2}}, {"drag", {4, 6}},
      {"wheel", {3, 3}},          {"key", {1, 3}},      {"type", {1, 1}},       {"wait", {1, 1}},
      {"wait-jobs", {0, 1}},      {"screenshot", {1, 1}}, {"measure", {1, 1}},  {"quit", {0, 0}},
  };
  return v;
}

}  // namespace

int scriptKeyCode(const std::string& name) {
  static const std::map<std::string, int> keys = {
      {"Left", GLFW_KEY_LEFT},       {"Right", GLFW_KEY_RIGHT},         {"Up", GLFW_KEY_UP},
      {"Down", GLFW_KEY_DOWN},       {"Space", GLFW_KEY_SPACE},         {"Enter", GLFW_KEY_ENTER},
      {"Escape", GLFW_KEY_ESCAPE},   {"Tab", GLFW_KEY_TAB},             {"PageUp", GLFW_KEY_PAGE_UP},
      {"PageDown", GLFW_KEY_PAGE_DOWN}, {"Home", GLFW_KEY_HOME},        {"End", GLFW_KEY_END},
      {"Delete", GLFW_KEY_DELETE},   {"Backspace", GLFW_KEY_BACKSPACE}, {"F1", GLFW_KEY_F1},
      {"LeftBracket", GLFW_KEY_LEFT_BRACKET}, {"RightBracket", GLFW_KEY_RIGHT_BRACKET},
  };
  const auto it = keys.find(name);
  if (it != keys.end()) return it->second;
  if (name.size() == 1 && std::isalpha(static_cast<unsigned char>(name[0])))
    return std::toupper(static_cast<unsigned char>(name[0]));  // GLFW_KEY_A == 'A'
  return -1;
}

bool parseScriptNumber(const std::string& s, double* out) {
  std::istringstream in(s);
  in >> *out;
  return !in.fail() && in.peek() == EOF && std::isfinite(*out);
}

namespace {

bool parseNumber(const std::string& s, double* out) { return parseScriptNumber(s, out); }

const char* const kTabs[] = {"Recording", "Map", "Builder", "Settings", "Frame", "Localise"};

// Splits a line into words; "..." groups, \" inside quotes is a quote.
bool splitWords(const std::string& line, std::vector<std::string>* words, std::string* error) {
  size_t i = 0;
  while (i < line.size()) {
    if (std::isspace(static_cast<unsigned char>(line[i]))) {
      ++i;
      continue;
    }
    std::string word;
    if (line[i] == '"') {
      ++i;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '"') {
          word += '"';
          i += 2;
        } else if (line[i] == '"') {
          closed = true;
          ++i;
          break;
        } else {
          word += line[i++];
        }
      }
      if (!closed) {
        *error = "unterminated quote";
        return false;
      }
    } else {
      while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) word += line[i++];
    }
    words->push_back(word);
  }
  return true;
}

}  // namespace

std::vector<ScriptCommand> parseScript(const std::string& text, const std::filesystem::path& file) {
  std::vector<ScriptCommand> out;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  auto bad = [&](const std::string& why) {
    throw InputError(file, "line " + std::to_string(number) + ": " + why);
  };
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<std::string> words;
    std::string error;
    if (!splitWords(line, &words, &error)) bad(error);
    if (words.empty()) continue;  // only whitespace (a stray carriage return, a form feed)
    ScriptCommand c;
    c.line = number;
    c.verb = words[0];
    c.args.assign(words.begin() + 1, words.end());
    const auto v = verbs().find(c.verb);
    if (v == verbs().end()) {
      std::string known;
      for (const auto& [name, counts] : verbs()) known += (known.empty() ? "" : ", ") + name;
      bad("unknown command '" + c.verb + "' (known: " + known + ")");
    }
    const int n = int(c.args.size());
    if (n < v->second.first || n > v->second.second)
      bad("'" + c.verb + "' takes " +
          (v->second.first == v->second.second ? std::to_string(v->second.first)
                                               : std::to_string(v->second.first) + " to " +
                                                     std::to_string(v->second.second)) +
          " argument(s), got " + std::to_string(n));
    // Numbers are checked now, so a typo fails before anything runs.
    auto numbers = [&](size_t from, size_t to) {
      for (size_t k = from; k < std::min(to, c.args.size()); ++k) {
        double x;
        if (!parseNumber(c.args[k], &x)) bad("'" + c.args[k] + "' is not a number");
      }
    };
    if (c.verb == "frame" || c.verb == "wait" || c.verb == "wait-jobs") numbers(0, 1);
    if (c.verb == "click-at" || c.verb == "wheel") numbers(0, 3);
    if (c.verb == "click" || c.verb == "double-click") {
      numbers(1, 3);
      for (size_t k = 1; k < c.args.size(); ++k) {
        double f = 0;
        parseNumber(c.args[k], &f);  // checked just above; std::stod would throw on "55e-325"
        if (f < 0 || f > 1) bad("click: the position inside the widget '" + c.args[k] + "' is not within 0..1");
      }
    }
    if (c.verb == "drag") {
      numbers(0, 4);
      for (size_t k = 4; k < c.args.size(); ++k) {
        double x;
        if (c.args[k] != "right" && !parseNumber(c.args[k], &x))
          bad("drag: '" + c.args[k] + "' is neither a frame count nor 'right'");
      }
    }
    if (c.verb == "key") {
      if (scriptKeyCode(c.args[0]) < 0) bad("unknown key '" + c.args[0] + "'");
      for (size_t k = 1; k < c.args.size(); ++k)
        if (c.args[k] != "ctrl" && c.args[k] != "shift") bad("key: '" + c.args[k] + "' is not ctrl or shift");
    }
    if (c.verb == "tab" && std::find(std::begin(kTabs), std::end(kTabs), c.args[0]) == std::end(kTabs))
      bad("unknown tab '" + c.args[0] + "' (Recording, Map, Builder, Settings, Frame, Localise)");
    if (c.verb == "measure" && c.args[0] != "begin" && c.args[0] != "end")
      bad("measure takes 'begin' or 'end'");
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<ScriptCommand> loadScript(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "cannot open the script");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseScript(ss.str(), file);
}


}  // namespace facet::ui
