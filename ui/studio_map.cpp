#include "ui/studio_map.h"

#include <algorithm>
#include <cctype>
#include <system_error>

#include "core/error.h"
#include "core/params.h"
#include "maps/gltf_export.h"
#include "maps/map_database.h"
#include "maps/map_json.h"

namespace facet::ui {

namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

bool contains(const std::string& haystack_lower, const std::string& needle_lower) {
  return haystack_lower.find(needle_lower) != std::string::npos;
}

// The message shown for an exception: InputError already names what it is
// about; anything else is a bug, but the studio keeps running and says so.
std::string describe(const std::exception& e, bool input_error) {
  return input_error ? std::string(e.what()) : std::string("internal error: ") + e.what();
}

// One line: the message row of the panel has no room for a paragraph.
std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  return s;
}

bool samePath(const fs::path& a, const fs::path& b) {
  std::error_code ec1, ec2;
  const fs::path ca = fs::weakly_canonical(a, ec1), cb = fs::weakly_canonical(b, ec2);
  return !ec1 && !ec2 && ca == cb;
}

}  // namespace

StudioMap::StudioMap() = default;
StudioMap::~StudioMap() = default;
StudioMap::StudioMap(StudioMap&&) noexcept = default;
StudioMap& StudioMap::operator=(StudioMap&&) noexcept = default;

const recognition::Map* StudioMap::map() const { return editor_ ? &editor_->map() : nullptr; }

fs::path StudioMap::path() const { return editor_ ? editor_->database().path() : fs::path(); }

bool StudioMap::readOnly() const { return editor_ && editor_->database().readOnly(); }
bool StudioMap::canUndo() const { return editor_ && !readOnly() && editor_->canUndo(); }
bool StudioMap::canRedo() const { return editor_ && !readOnly() && editor_->canRedo(); }

const recognition::LocalModel* StudioMap::selected() const {
  if (!editor_ || selected_id_ < 0) return nullptr;
  const int k = editor_->map().indexOf(selected_id_);
  return k < 0 ? nullptr : &editor_->map().models[size_t(k)];
}

bool StudioMap::fail(const std::string& message) {
  message_ = oneLine(message);
  failed_ = true;
  return false;
}

void StudioMap::succeed(const std::string& message) {
  message_ = oneLine(message);
  failed_ = false;
}

void StudioMap::afterMapChange() {
  ++version_;
  // A removed (or merged-away, or undone-add) model cannot stay selected.
  if (selected_id_ >= 0 && editor_->map().indexOf(selected_id_) < 0) selected_id_ = -1;
}

bool StudioMap::openMap(const fs::path& path) {
  requested_path_ = path;
  try {
    if (path.empty()) throw InputError("", "no map path given");
    auto opened = std::make_unique<maps::MapEditor>(maps::MapDatabase::open(path));
    editor_ = std::move(opened);
  } catch (const InputError& e) {
    return fail("could not open: " + describe(e, true) + (editor_ ? " (the previous map stays open)" : ""));
  } catch (const std::exception& e) {
    return fail("could not open: " + describe(e, false) + (editor_ ? " (the previous map stays open)" : ""));
  }
  selected_id_ = -1;
  ++opened_version_;
  afterMapChange();
  const size_t n = editor_->map().models.size();
  succeed("opened " + path.filename().string() + ": " + std::to_string(n) + " local model" + (n == 1 ? "" : "s") +
          (readOnly() ? " (read-only)" : ""));
  return true;
}

void StudioMap::closeMap() {
  if (!editor_) return;
  editor_.reset();
  selected_id_ = -1;
  ++version_;
  ++opened_version_;
  succeed("closed the map");
}

bool StudioMap::selectModel(int id) {
  if (id < 0) {
    selected_id_ = -1;
    return true;
  }
  if (!editor_ || editor_->map().indexOf(id) < 0)
    return fail("local model " + std::to_string(id) + " is not in the map");
  selected_id_ = id;
  return true;
}

void StudioMap::setFilter(const std::string& text) { filter_ = text; }

std::vector<int> StudioMap::filteredModels() const {
  std::vector<int> ids;
  if (!editor_) return ids;
  const std::string needle = lower(filter_);
  for (const recognition::LocalModel& m : editor_->map().models) {
    bool match = needle.empty() || contains(lower(m.name), needle) || contains(std::to_string(m.id), needle) ||
                 contains(lower(m.notes), needle);
    for (size_t t = 0; !match && t < m.tags.size(); ++t) match = contains(lower(m.tags[t]), needle);
    if (match) ids.push_back(m.id);
  }
  return ids;
}

template <class BuildEdit>
bool StudioMap::edit(BuildEdit build) {
  if (!editor_) return fail("no map is open");
  // Said before building the edit: "read-only" is the useful answer, not
  // whatever the edit would have complained about.
  if (readOnly()) return fail("the map is read-only: nothing was changed (Save as writes an editable copy)");
  try {
    const maps::EditRecord record = editor_->apply(build(editor_->map()));
    afterMapChange();
    succeed(record.summary);
    return true;
  } catch (const InputError& e) {
    return fail(describe(e, true));
  } catch (const std::exception& e) {
    return fail(describe(e, false));
  }
}

bool StudioMap::rename(int id, const std::string& name) {
  return edit([&](const recognition::Map& m) { return maps::renameModel(m, id, name); });
}

bool StudioMap::remove(int id) {
  return edit([&](const recognition::Map& m) { return maps::removeModel(m, id); });
}

bool StudioMap::merge(int keep, int other) {
  const bool ok = edit([&](const recognition::Map& m) {
    // The limits the map was built with, as `facet map edit merge` uses.
    ParamSet params;
    for (const auto& [name, value] : m.params) {
      try {
        params.set(name, value);
      } catch (const std::exception&) {
        // A parameter of another version: the defaults are a fine limit.
      }
    }
    return maps::mergeModels(m, keep, other, params.getInt("recognition.model_surfaces"),
                             params.getInt("recognition.model_lines"));
  });
  if (ok) selected_id_ = keep;
  return ok;
}

bool StudioMap::repose(int id, const Eigen::Isometry3d& T_map_model) {
  return edit([&](const recognition::Map& m) { return maps::reposeModel(m, id, T_map_model); });
}

bool StudioMap::setNotes(int id, const std::string& notes) {
  return edit([&](const recognition::Map& m) { return maps::setNotes(m, id, notes); });
}

bool StudioMap::addTag(int id, const std::string& tag) {
  return edit([&](const recognition::Map& m) { return maps::addTags(m, id, {tag}); });
}

bool StudioMap::removeTag(int id, const std::string& tag) {
  return edit([&](const recognition::Map& m) { return maps::removeTags(m, id, {tag}); });
}

bool StudioMap::undo() {
  if (!editor_) return fail("no map is open");
  if (readOnly()) return fail("the map is read-only: nothing to undo here");
  try {
    const std::optional<maps::EditRecord> r = editor_->undo();
    if (!r) return fail("nothing to undo");
    afterMapChange();
    succeed("undid: " + r->summary);
    return true;
  } catch (const InputError& e) {
    return fail(describe(e, true));
  } catch (const std::exception& e) {
    return fail(describe(e, false));
  }
}

bool StudioMap::redo() {
  if (!editor_) return fail("no map is open");
  if (readOnly()) return fail("the map is read-only: nothing to redo here");
  try {
    const std::optional<maps::EditRecord> r = editor_->redo();
    if (!r) return fail("nothing to redo");
    afterMapChange();
    succeed("redid: " + r->summary);
    return true;
  } catch (const InputError& e) {
    return fail(describe(e, true));
  } catch (const std::exception& e) {
    return fail(describe(e, false));
  }
}

bool StudioMap::exportGltf(const fs::path& path) {
  if (!editor_) return fail("no map is open");
  if (path.empty()) return fail("no glTF path given");
  try {
    exportMapGltf(editor_->map(), path);
  } catch (const InputError& e) {
    return fail(describe(e, true));
  } catch (const std::exception& e) {
    return fail(describe(e, false));
  }
  succeed("exported glTF to " + path.string());
  return true;
}

bool StudioMap::exportJson(const fs::path& path) {
  if (!editor_) return fail("no map is open");
  if (path.empty()) return fail("no JSON path given");
  try {
    maps::exportMapJson(editor_->map(), path);
  } catch (const InputError& e) {
    return fail(describe(e, true));
  } catch (const std::exception& e) {
    return fail(describe(e, false));
  }
  succeed("exported JSON to " + path.string());
  return true;
}

bool StudioMap::saveAs(const fs::path& path) {
  if (!editor_) return fail("no map is open");
  if (path.empty()) return fail("no path given to save to");
  // Renaming a new file over the open database would leave this session
  // writing to the replaced one; and every edit is already in the file.
  if (samePath(path, editor_->database().path()))
    return fail("that is the open map: every edit is already saved in it");
  try {
    maps::saveMapDatabase(editor_->map(), path);
    auto reopened = std::make_unique<maps::MapEditor>(maps::MapDatabase::open(path));
    editor_ = std::move(reopened);
  } catch (const InputError& e) {
    return fail(describe(e, true));
  } catch (const std::exception& e) {
    return fail(describe(e, false));
  }
  ++opened_version_;
  afterMapChange();
  requested_path_ = path;
  succeed("saved as " + path.string() + " (now editing it)");
  return true;
}

bool StudioMap::addModel(recognition::LocalModel model) {
  const bool ok = edit([&](const recognition::Map& m) { return maps::addModel(m, std::move(model)); });
  // The new model is the last one (maps::addModel appends it).
  if (ok && !editor_->map().models.empty()) selected_id_ = editor_->map().models.back().id;
  return ok;
}

bool StudioMap::setFeatureIgnored(int id, maps::FeatureKind kind, const std::vector<int>& indices, bool ignored) {
  return edit([&](const recognition::Map& m) {
    return maps::flagFeatures(m, id, kind, indices, ignored, std::nullopt);
  });
}

bool StudioMap::setFeatureLabel(int id, maps::FeatureKind kind, int index, const std::string& label) {
  return edit([&](const recognition::Map& m) {
    return maps::flagFeature(m, id, kind, index, std::nullopt, label);
  });
}

bool StudioMap::createMap(const fs::path& path, const recognition::Map& map, bool replace) {
  if (path.empty()) return fail("no path given for the new map");
  if (editor_ && samePath(path, editor_->database().path()))
    return fail("that is the open map: choose another path for the new one");
  std::error_code ec;
  if (!replace && fs::exists(path, ec))
    return fail(path.string() + " exists: choose another path or allow replacing it");
  try {
    maps::saveMapDatabase(map, path);
    auto opened = std::make_unique<maps::MapEditor>(maps::MapDatabase::open(path));
    editor_ = std::move(opened);
  } catch (const InputError& e) {
    return fail(describe(e, true) + (editor_ ? " (the previous map stays open)" : ""));
  } catch (const std::exception& e) {
    return fail(describe(e, false) + (editor_ ? " (the previous map stays open)" : ""));
  }
  requested_path_ = path;
  selected_id_ = -1;
  ++opened_version_;
  afterMapChange();
  const size_t n = editor_->map().models.size();
  succeed("created " + path.filename().string() + ": " + std::to_string(n) + " local model" + (n == 1 ? "" : "s"));
  return true;
}

}  // namespace facet::ui
