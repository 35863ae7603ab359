#include "maps/map_edit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/error.h"
#include "core/recognition/model_builder.h"

namespace facet::maps {

using recognition::LocalModel;
using recognition::Map;

namespace {

std::string modelWhere(int id) { return "local model " + std::to_string(id); }

const LocalModel& find(const Map& map, int id) {
  const int k = map.indexOf(id);
  if (k < 0) {
    std::ostringstream ids;
    for (size_t i = 0; i < map.models.size() && i < 12; ++i) ids << (i ? ", " : "") << map.models[i].id;
    if (map.models.size() > 12) ids << ", ...";
    throw InputError(modelWhere(id), map.models.empty() ? std::string("the map has no local models")
                                                        : "is not in the map (its ids: " + ids.str() + ")");
  }
  return map.models[size_t(k)];
}

// A change of one existing model: before = as it is, after = `edit` applied to a copy.
template <class F>
ModelChange changeOf(const LocalModel& m, F edit) {
  ModelChange c;
  c.id = m.id;
  c.before = m;
  c.after = m;
  edit(*c.after);
  return c;
}

std::string inQuotes(const std::string& s) { return "\"" + s + "\""; }

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

void checkTag(const std::string& tag, int id) {
  if (tag.empty()) throw InputError(modelWhere(id), "a tag cannot be empty");
  if (tag.find_first_of(",\n\r\t") != std::string::npos)
    throw InputError(modelWhere(id), "tag " + inQuotes(tag) + " holds a comma, tab or line break");
}

}  // namespace

Edit addModel(const Map& map, LocalModel model) {
  int id = 0;
  for (const auto& m : map.models) id = std::max(id, m.id + 1);
  model.id = id;
  if (!map.models.empty() && model.name.empty()) model.name = "model-" + std::to_string(id);
  Edit e;
  e.kind = "add";
  e.summary = "added local model " + std::to_string(id) + " " + inQuotes(model.name) + " (" +
              std::to_string(model.surfaces.size()) + " surfaces, " + std::to_string(model.lines.size()) + " lines)";
  ModelChange c;
  c.id = id;
  c.after = std::move(model);
  e.changes.push_back(std::move(c));
  return e;
}

Edit removeModel(const Map& map, int id) {
  const LocalModel& m = find(map, id);
  Edit e;
  e.kind = "remove";
  e.summary = "removed local model " + std::to_string(id) + " " + inQuotes(m.name);
  ModelChange c;
  c.id = id;
  c.before = m;
  e.changes.push_back(std::move(c));
  return e;
}

Edit renameModel(const Map& map, int id, const std::string& name) {
  const LocalModel& m = find(map, id);
  if (name.empty()) throw InputError(modelWhere(id), "a local model's name cannot be empty");
  if (name.find_first_of("\n\r") != std::string::npos)
    throw InputError(modelWhere(id), "a local model's name is one line (it holds a line break)");
  Edit e;
  e.kind = "rename";
  e.summary = "renamed local model " + std::to_string(id) + " from " + inQuotes(m.name) + " to " + inQuotes(name);
  e.changes.push_back(changeOf(m, [&](LocalModel& x) { x.name = name; }));
  return e;
}

Edit setNotes(const Map& map, int id, const std::string& notes) {
  const LocalModel& m = find(map, id);
  Edit e;
  e.kind = "notes";
  e.summary = notes.empty() ? "cleared the notes of local model " + std::to_string(id)
                            : "set the notes of local model " + std::to_string(id) + " (" +
                                  std::to_string(notes.size()) + " bytes)";
  e.changes.push_back(changeOf(m, [&](LocalModel& x) { x.notes = notes; }));
  return e;
}

Edit addTags(const Map& map, int id, const std::vector<std::string>& tags) {
  const LocalModel& m = find(map, id);
  if (tags.empty()) throw InputError(modelWhere(id), "no tag given");
  for (const auto& t : tags) checkTag(t, id);
  Edit e;
  e.kind = "tag";
  e.summary = "tagged local model " + std::to_string(id) + " with " + joined(tags);
  e.changes.push_back(changeOf(m, [&](LocalModel& x) {
    for (const auto& t : tags)
      if (std::find(x.tags.begin(), x.tags.end(), t) == x.tags.end()) x.tags.push_back(t);
  }));
  return e;
}

Edit removeTags(const Map& map, int id, const std::vector<std::string>& tags) {
  const LocalModel& m = find(map, id);
  if (tags.empty()) throw InputError(modelWhere(id), "no tag given");
  for (const auto& t : tags)
    if (std::find(m.tags.begin(), m.tags.end(), t) == m.tags.end())
      throw InputError(modelWhere(id), "has no tag " + inQuotes(t) + (m.tags.empty() ? " (it has none)" : " (its tags: " + joined(m.tags) + ")"));
  Edit e;
  e.kind = "untag";
  e.summary = "removed tag(s) " + joined(tags) + " from local model " + std::to_string(id);
  e.changes.push_back(changeOf(m, [&](LocalModel& x) {
    x.tags.erase(std::remove_if(x.tags.begin(), x.tags.end(),
                                [&](const std::string& t) { return std::find(tags.begin(), tags.end(), t) != tags.end(); }),
                 x.tags.end());
  }));
  return e;
}

Edit reposeModel(const Map& map, int id, const Eigen::Isometry3d& T_map_model) {
  const LocalModel& m = find(map, id);
  const Eigen::Matrix3d R = T_map_model.linear();
  if (!T_map_model.matrix().allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      R.determinant() < 0)
    throw InputError(modelWhere(id), "the new pose is not a rigid transform (finite, orthonormal, det +1)");
  Edit e;
  e.kind = "repose";
  const Eigen::Vector3d d = T_map_model.translation() - m.T_map_model.translation();
  const double turn_deg =
      Eigen::AngleAxisd(m.T_map_model.linear().transpose() * T_map_model.linear()).angle() * 180 / M_PI;
  std::ostringstream s;
  s.precision(3);
  s << "moved local model " << id << " by " << d.norm() << " m and turned it by " << turn_deg << " deg";
  e.summary = s.str();
  e.changes.push_back(changeOf(m, [&](LocalModel& x) { x.T_map_model = T_map_model; }));
  return e;
}

Edit mergeModels(const Map& map, int keep, int other, int max_surfaces, int max_lines) {
  if (keep == other) throw InputError(modelWhere(keep), "cannot be merged into itself");
  const LocalModel& a = find(map, keep);
  const LocalModel& b = find(map, other);
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> T_a_part = {
      Eigen::Isometry3d::Identity(), a.T_map_model.inverse() * b.T_map_model};
  LocalModel fused = recognition::fuseLocalModels({a, b}, T_a_part, max_surfaces, max_lines);
  fused.id = a.id;
  fused.name = a.name;
  fused.T_map_model = a.T_map_model;
  fused.gravity = a.gravity;
  fused.thumbnail_jpeg = a.thumbnail_jpeg;
  fused.tags = a.tags;
  for (const auto& t : b.tags)
    if (std::find(fused.tags.begin(), fused.tags.end(), t) == fused.tags.end()) fused.tags.push_back(t);
  fused.notes = a.notes;
  if (!b.notes.empty()) fused.notes += (fused.notes.empty() ? "" : "\n") + b.notes;
  Edit e;
  e.kind = "merge";
  e.summary = "merged local model " + std::to_string(other) + " " + inQuotes(b.name) + " into " + std::to_string(keep) +
              " " + inQuotes(a.name);
  ModelChange ca;
  ca.id = keep;
  ca.before = a;
  ca.after = std::move(fused);
  ModelChange cb;
  cb.id = other;
  cb.before = b;
  e.changes.push_back(std::move(ca));
  e.changes.push_back(std::move(cb));
  return e;
}

Edit flagFeatures(const Map& map, int id, FeatureKind kind, const std::vector<int>& indices,
                  std::optional<bool> ignored, std::optional<std::string> label) {
  const LocalModel& m = find(map, id);
  const bool surface = kind == FeatureKind::kSurface;
  const size_t count = surface ? m.surfaces.size() : m.lines.size();
  const char* what = surface ? "surface" : "line";
  if (indices.empty()) throw InputError(modelWhere(id), std::string("no ") + what + " given");
  for (int index : indices)
    if (index < 0 || size_t(index) >= count)
      throw InputError(modelWhere(id), std::string(what) + " " + std::to_string(index) + " is out of range (it has " +
                                           std::to_string(count) + " " + what + "s, 0.." +
                                           std::to_string(int(count) - 1) + ")");
  if (!ignored && !label) throw InputError(modelWhere(id), "nothing to change: give a flag or a label");
  if (label && label->find_first_of("\n\r") != std::string::npos)
    throw InputError(modelWhere(id), "a feature's label is one line (it holds a line break)");
  Edit e;
  e.kind = "flag";
  std::ostringstream s;
  s << (ignored ? (*ignored ? "ignored " : "un-ignored ") : "labelled ");
  if (indices.size() == 1)
    s << what << " " << indices.front();
  else
    s << indices.size() << " " << what << "s";
  s << " of local model " << id;
  if (label) s << (ignored ? ", label " : " ") << inQuotes(*label);
  e.summary = s.str();
  e.changes.push_back(changeOf(m, [&](LocalModel& x) {
    auto apply = [&](auto& f) {
      if (ignored) f.ignored = *ignored;
      if (label) f.label = *label;
    };
    for (int index : indices) {
      if (surface)
        apply(x.surfaces[size_t(index)]);
      else
        apply(x.lines[size_t(index)]);
    }
  }));
  return e;
}

Edit flagFeature(const Map& map, int id, FeatureKind kind, int index, std::optional<bool> ignored,
                 std::optional<std::string> label) {
  return flagFeatures(map, id, kind, {index}, ignored, std::move(label));
}

void applyChanges(Map* map, const std::vector<ModelChange>& changes) {
  for (const auto& c : changes) {
    const int k = map->indexOf(c.id);
    if (c.after) {
      if (c.after->id != c.id) throw std::logic_error("applyChanges: change " + std::to_string(c.id) + " holds another id");
      if (k >= 0)
        map->models[size_t(k)] = *c.after;
      else
        map->models.push_back(*c.after);
    } else {
      if (k < 0) throw std::logic_error("applyChanges: local model " + std::to_string(c.id) + " to remove is not there");
      map->models.erase(map->models.begin() + k);
    }
  }
}

std::string utcNow() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

MapEditor::MapEditor(MapDatabase db) : db_(std::move(db)), map_(db_.load()) { refreshUndoState(); }

// What undo() and redo() would find, read once per change of the log (the
// studio asks every frame).
void MapEditor::refreshUndoState() {
  const auto h = db_.history();
  auto newest_done = std::find_if(h.rbegin(), h.rend(), [](const EditRecord& r) { return !r.undone; });
  can_undo_ = newest_done != h.rend() && newest_done->undoable;
  can_redo_ = std::any_of(h.begin(), h.end(), [](const EditRecord& r) { return r.undone; });
}

EditRecord MapEditor::apply(Edit edit) {
  const std::string now = utcNow();
  for (auto& c : edit.changes)
    if (c.after) c.after->edited_utc = now;
  EditRecord r = db_.commitEdit(edit.kind, edit.summary, edit.changes);
  applyChanges(&map_, edit.changes);
  refreshUndoState();
  return r;
}

std::optional<EditRecord> MapEditor::undo() {
  std::vector<ModelChange> applied;
  auto r = db_.undo(&applied);
  if (r) applyChanges(&map_, applied), refreshUndoState();
  return r;
}

std::optional<EditRecord> MapEditor::redo() {
  std::vector<ModelChange> applied;
  auto r = db_.redo(&applied);
  if (r) applyChanges(&map_, applied), refreshUndoState();
  return r;
}

}  // namespace facet::maps
