// facet map show | edit | undo | redo | history | check: the operator's side
// of a map database (maps/map_edit.h). Every edit is one transaction logged
// with its time; undo and redo walk that log, so they work across runs.
#include <cstdio>
#include <iostream>
#include <sstream>

#include "app/commands/cli_common.h"
#include "core/error.h"
#include "core/recognition/map_builder.h"
#include "core/recognition/model_builder.h"
#include "maps/map_database.h"
#include "maps/map_edit.h"

namespace facet::cli {

namespace {

using recognition::LocalModel;
using recognition::Map;

struct EditArgs {
  std::string map;
  int id = -1, other = -1;
  std::string text;
  std::vector<std::string> words;
  std::string kind = "surface";
  std::vector<int> indices;
  std::vector<double> translation, quaternion;
  // add
  std::string recording, frames, name;
  RecordingOptions rec;
  std::string calibration;
  ParamSet rec_params;
};

void printRecord(const maps::EditRecord& r, const char* verb) {
  std::printf("%s #%lld (%s, %s): %s\n", verb, static_cast<long long>(r.seq), r.kind.c_str(), r.time_utc.c_str(),
              r.summary.c_str());
}

// Opens for editing; a legacy binary map is refused with the way out.
maps::MapEditor openEditor(const std::string& path) {
  return maps::MapEditor(maps::MapDatabase::open(path));
}

void runEdit(const EditArgs& a, const std::function<maps::Edit(const Map&)>& make) {
  maps::MapEditor editor = openEditor(a.map);
  const maps::EditRecord r = editor.apply(make(editor.map()));
  printRecord(r, "edit");
}

void runShow(const std::string& path, int id, bool features) {
  const Map map = maps::loadAnyMap(path);
  if (id < 0) {
    std::printf("%s: %zu local models, camera %dx%d fx %.2f fy %.2f, descriptor %s, built from %s%s\n", path.c_str(),
                map.models.size(), map.camera.width, map.camera.height, map.camera.fx, map.camera.fy,
                map.descriptor.empty() ? "none" : map.descriptor.c_str(), map.source.c_str(),
                map.poses_known ? "" : " (no poses)");
    std::printf("  %-4s %-22s %8s %6s %6s %7s  %-20s %s\n", "id", "name", "surfaces", "lines", "images", "ignored",
                "edited", "tags / notes");
    for (const auto& m : map.models) {
      int ignored = 0;
      for (const auto& s : m.surfaces) ignored += s.ignored;
      for (const auto& l : m.lines) ignored += l.ignored;
      std::string tags;
      for (const auto& t : m.tags) tags += (tags.empty() ? "[" : ", ") + t;
      if (!tags.empty()) tags += "] ";
      std::printf("  %-4d %-22s %8zu %6zu %6zu %7d  %-20s %s%s\n", m.id, m.name.c_str(), m.surfaces.size(),
                  m.lines.size(), m.source_frames.size(), ignored, m.edited_utc.empty() ? "-" : m.edited_utc.c_str(),
                  tags.c_str(), m.notes.substr(0, m.notes.find('\n')).c_str());
    }
    return;
  }
  const int k = map.indexOf(id);
  if (k < 0) throw InputError(path, "has no local model " + std::to_string(id) + " (see `facet map show " + path + "`)");
  const LocalModel& m = map.models[size_t(k)];
  const Eigen::Vector3d t = m.T_map_model.translation();
  const Eigen::Quaterniond q(m.T_map_model.linear());
  std::printf("local model %d \"%s\"\n", m.id, m.name.c_str());
  std::printf("  T_map_model: t = (%.4f, %.4f, %.4f) m, q (w x y z) = (%.5f, %.5f, %.5f, %.5f)\n", t.x(), t.y(),
              t.z(), q.w(), q.x(), q.y(), q.z());
  if (!m.gravity.isZero())
    std::printf("  gravity (model frame): (%.4f, %.4f, %.4f)\n", m.gravity.x(), m.gravity.y(), m.gravity.z());
  std::printf("  images: ");
  for (size_t s = 0; s < m.source_frames.size(); ++s) std::printf("%s%s", s ? ", " : "", m.source_frames[s].c_str());
  std::printf("\n  tags: ");
  for (size_t s = 0; s < m.tags.size(); ++s) std::printf("%s%s", s ? ", " : "", m.tags[s].c_str());
  std::printf("%s\n  edited: %s\n", m.tags.empty() ? "-" : "", m.edited_utc.empty() ? "never (as built)" : m.edited_utc.c_str());
  if (!m.notes.empty()) std::printf("  notes:\n    %s\n", m.notes.c_str());
  std::printf("  %zu surfaces, %zu lines, thumbnail %zu bytes\n", m.surfaces.size(), m.lines.size(), m.thumbnail_jpeg.size());
  if (!features) return;
  std::printf("  %-3s %-26s %8s %8s %7s %6s %5s  %s\n", "#", "normal", "rho (m)", "area m2", "pixels", "cells", "flag",
              "label");
  for (size_t s = 0; s < m.surfaces.size(); ++s) {
    const auto& f = m.surfaces[s];
    std::printf("  %-3zu (%7.4f, %7.4f, %7.4f) %8.4f %8.3f %7d %6zu %5s  %s\n", s, f.n.x(), f.n.y(), f.n.z(), f.rho_m,
                f.area_m2, f.pixel_count, f.descriptor.cells.size(), f.ignored ? "ign" : "", f.label.c_str());
  }
  std::printf("  %-3s %-12s %9s %5s  %s\n", "#", "type", "length m", "flag", "label");
  for (size_t l = 0; l < m.lines.size(); ++l) {
    const auto& f = m.lines[l];
    static const char* kTypes[] = {"occluding", "intersection", "colour"};
    std::printf("  %-3zu %-12s %9.3f %5s  %s\n", l, f.type >= 0 && f.type < 3 ? kTypes[f.type] : "?", f.length_m,
                f.ignored ? "ign" : "", f.label.c_str());
  }
}

void runHistory(const std::string& path) {
  const auto db = maps::MapDatabase::open(path, maps::OpenMode::kReadOnly);
  const auto h = db.history();
  if (h.empty()) std::printf("%s: no edits yet\n", path.c_str());
  for (const auto& r : h)
    std::printf("  #%-4lld %s  %-7s %s%s\n", static_cast<long long>(r.seq), r.time_utc.c_str(), r.kind.c_str(),
                r.summary.c_str(), r.undone ? "  (undone)" : "");
}

void runCheck(const std::string& path) {
  const auto db = maps::MapDatabase::open(path, maps::OpenMode::kReadOnly);
  const std::string problem = db.integrityProblem();
  if (!problem.empty()) throw InputError(path, "integrity check failed: " + problem);
  const Map map = db.load();
  const auto size = db.sizeReport();
  std::printf("%s: ok (schema version %d, %zu local models, %.1f KiB, %.1f KiB per local model: features %.1f, "
              "thumbnail %.1f)\n",
              path.c_str(), db.schemaVersion(), map.models.size(), size.file_bytes / 1024.0,
              size.file_bytes / 1024.0 / std::max<size_t>(1, size.models),
              size.feature_bytes / 1024.0 / std::max<size_t>(1, size.models),
              size.thumbnail_bytes / 1024.0 / std::max<size_t>(1, size.models));
}

LocalModel buildFromRecording(const EditArgs& a, const Map& map) {
  auto rec = openFromFlags(a.recording, a.rec, a.calibration, a.rec_params);
  checkSameCamera(map.camera, *rec, a.map);
  std::vector<int> frames;
  std::stringstream s(a.frames);
  std::string item;
  while (std::getline(s, item, ',')) {
    try {
      frames.push_back(std::stoi(item));
    } catch (const std::exception&) {
      throw std::invalid_argument("--frames: expected a comma-separated list of frame numbers, got '" + item + "'");
    }
  }
  const ParamSet params = paramsOfMap(map, a.map);
  const auto processing = recognition::frameProcessorOptionsFromParams(params, map.descriptor.empty() ? "none" : map.descriptor);
  LocalModel m = recognition::buildLocalModel(*rec, processing, frames);
  if (!a.name.empty()) m.name = a.name;
  if (!map.poses_known) m.T_map_model = Eigen::Isometry3d::Identity();
  return m;
}

}  // namespace

void addMapEditCommands(CLI::App& map) {
  auto show_path = std::make_shared<std::string>();
  auto show_id = std::make_shared<int>(-1);
  auto show_features = std::make_shared<bool>(false);
  auto* show = map.add_subcommand("show", "A map's local models, or one of them in detail (its features with --features)");
  show->alias("info");
  show->add_option("map", *show_path, "Map file")->required();
  show->add_option("id", *show_id, "Local model id (see the list)");
  show->add_flag("--features", *show_features, "With an id: list every surface and line with its flag and label");
  show->callback([=] { setExitCode(runGuarded([&] { runShow(*show_path, *show_id, *show_features); })); });

  auto a = std::make_shared<EditArgs>();
  auto* edit = map.add_subcommand("edit", "Edit a map database: one transaction per edit, logged for undo/redo");
  edit->add_option("map", a->map, "Map database (*.facetmap)")->required();
  edit->require_subcommand(1);
  auto on = [&](CLI::App* c, std::function<maps::Edit(const Map&)> make) {
    c->callback([a, make] { setExitCode(runGuarded([&] { runEdit(*a, make); })); });
  };
  auto* rename = edit->add_subcommand("rename", "Rename a local model");
  rename->add_option("id", a->id, "Local model id")->required();
  rename->add_option("name", a->text, "New name")->required();
  on(rename, [a](const Map& m) { return maps::renameModel(m, a->id, a->text); });

  auto* notes = edit->add_subcommand("notes", "Set a local model's notes (\"\" clears them)");
  notes->add_option("id", a->id, "Local model id")->required();
  notes->add_option("text", a->text, "The notes")->required();
  on(notes, [a](const Map& m) { return maps::setNotes(m, a->id, a->text); });

  auto* tag = edit->add_subcommand("tag", "Add tags to a local model");
  tag->add_option("id", a->id, "Local model id")->required();
  tag->add_option("tags", a->words, "Tags")->required();
  on(tag, [a](const Map& m) { return maps::addTags(m, a->id, a->words); });

  auto* untag = edit->add_subcommand("untag", "Remove tags from a local model");
  untag->add_option("id", a->id, "Local model id")->required();
  untag->add_option("tags", a->words, "Tags")->required();
  on(untag, [a](const Map& m) { return maps::removeTags(m, a->id, a->words); });

  auto* remove = edit->add_subcommand("remove", "Remove a local model");
  remove->add_option("id", a->id, "Local model id")->required();
  on(remove, [a](const Map& m) { return maps::removeModel(m, a->id); });

  auto* merge = edit->add_subcommand("merge", "Fuse local model OTHER into KEEP (its frame) and remove OTHER");
  merge->add_option("keep", a->id, "Local model kept")->required();
  merge->add_option("other", a->other, "Local model merged into it")->required();
  on(merge, [a](const Map& m) {
    const ParamSet p = paramsOfMap(m, a->map);
    return maps::mergeModels(m, a->id, a->other, p.getInt("recognition.model_surfaces"),
                             p.getInt("recognition.model_lines"));
  });

  auto* repose = edit->add_subcommand("repose", "Set a local model's pose in the map (T_map_model)");
  repose->add_option("id", a->id, "Local model id")->required();
  repose->add_option("--translation", a->translation, "X Y Z (m)")->expected(3)->required();
  repose->add_option("--quaternion", a->quaternion, "W X Y Z (normalised here; default 1 0 0 0)")->expected(4);
  on(repose, [a](const Map& m) {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    if (!a->quaternion.empty()) {
      q = Eigen::Quaterniond(a->quaternion[0], a->quaternion[1], a->quaternion[2], a->quaternion[3]);
      if (!(q.norm() > 1e-9)) throw std::invalid_argument("--quaternion: a zero quaternion is no rotation");
      q.normalize();
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.toRotationMatrix();
    T.translation() = Eigen::Vector3d(a->translation[0], a->translation[1], a->translation[2]);
    return maps::reposeModel(m, a->id, T);
  });

  for (const char* verb : {"ignore", "use"}) {
    const bool ignore = std::string(verb) == "ignore";
    auto* c = edit->add_subcommand(verb, ignore ? "Flag features as ignored (recognition leaves them out)"
                                                : "Clear the ignored flag of features");
    c->add_option("id", a->id, "Local model id")->required();
    c->add_option("kind", a->kind, "surface or line")->check(CLI::IsMember({"surface", "line"}))->required();
    c->add_option("indices", a->indices, "Feature indices (see `facet map show MAP ID --features`)")->required();
    on(c, [a, ignore](const Map& m) {
      const auto kind = a->kind == "line" ? maps::FeatureKind::kLine : maps::FeatureKind::kSurface;
      return maps::flagFeatures(m, a->id, kind, a->indices, ignore, std::nullopt);
    });
  }

  auto* label = edit->add_subcommand("label", "Label a feature (\"\" clears the label)");
  label->add_option("id", a->id, "Local model id")->required();
  label->add_option("kind", a->kind, "surface or line")->check(CLI::IsMember({"surface", "line"}))->required();
  label->add_option("index", a->other, "Feature index")->required();
  label->add_option("text", a->text, "Label")->required();
  on(label, [a](const Map& m) {
    return maps::flagFeature(m, a->id, a->kind == "line" ? maps::FeatureKind::kLine : maps::FeatureKind::kSurface,
                             a->other, std::nullopt, a->text);
  });

  auto* add = edit->add_subcommand("add", "Add a local model from frames of a recording (one viewpoint; fused)");
  add->add_option("recording", a->recording, "Recording folder")->required();
  add->add_option("--frames", a->frames, "Frame numbers, comma-separated (the first is the reference image)")->required();
  add->add_option("--name", a->name, "Name (default: the first frame's name)");
  addRecordingFlags(*add, a->rec, a->calibration, a->rec_params);
  on(add, [a](const Map& m) { return maps::addModel(m, buildFromRecording(*a, m)); });

  for (const char* verb : {"undo", "redo"}) {
    const bool undo = std::string(verb) == "undo";
    auto path = std::make_shared<std::string>();
    auto* c = map.add_subcommand(verb, undo ? "Undo the newest edit that is not undone" : "Redo the oldest undone edit");
    c->add_option("map", *path, "Map database")->required();
    c->callback([path, undo] {
      setExitCode(runGuarded([&] {
        maps::MapEditor editor = openEditor(*path);
        const auto r = undo ? editor.undo() : editor.redo();
        if (!r) throw InputError(*path, undo ? "nothing to undo" : "nothing to redo");
        printRecord(*r, undo ? "undid" : "redid");
      }));
    });
  }

  auto hist = std::make_shared<std::string>();
  auto* history = map.add_subcommand("history", "The edit log: every edit with its time (undone ones marked)");
  history->add_option("map", *hist, "Map database")->required();
  history->callback([hist] { setExitCode(runGuarded([&] { runHistory(*hist); })); });

  auto chk = std::make_shared<std::string>();
  auto* check = map.add_subcommand("check", "Integrity check (SQLite and every blob's checksum) and sizes");
  check->add_option("map", *chk, "Map database")->required();
  check->callback([chk] { setExitCode(runGuarded([&] { runCheck(*chk); })); });
}

}  // namespace facet::cli
