// The operator's edits (maps/map_edit.h): each builder's change, its errors,
// undo as "before states back", and MapEditor keeping the in-memory map and
// the database in step across processes (reopen) and read-only files.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include "core/error.h"
#include "core/recognition/model_builder.h"
#include "maps/map_database.h"
#include "maps/map_edit.h"
#include "map_samples.h"
#include "test_support.h"

namespace facet {
namespace {

using maps::Edit;
using maps::FeatureKind;
using recognition::LocalModel;
using recognition::Map;
using recognition::ModelLine;
using recognition::ModelSurface;

// Three views 0.3 m apart of one wall (normal -z, 3 m ahead) and a floor;
// each local model sees them in its own frame.
Map twoViewMap() {
  Map map;
  map.camera = {640, 480, 525, 525, 319.5, 239.5};
  map.source = "test";
  for (int k = 0; k < 3; ++k) {
    LocalModel m;
    m.id = 10 + k;  // ids need not be indices
    m.name = "frame-" + std::to_string(k);
    m.T_map_model.translation() = Eigen::Vector3d(0.3 * k, 0, 0);
    m.source_frames = {m.name};
    m.T_model_source = {Eigen::Isometry3d::Identity()};
    // The same two planes in the map frame, so in each model frame shifted by -0.3 k in x.
    const Eigen::Vector3d shift(-0.3 * k, 0, 0);
    m.surfaces.push_back(test::planeSurface(Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0, 3) + shift));
    m.surfaces.push_back(test::planeSurface(Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 1.2, 2) + shift));
    ModelLine l;
    l.p0_m = Eigen::Vector3d(-1, 1.2, 3) + shift, l.p1_m = Eigen::Vector3d(1, 1.2, 3) + shift;
    l.direction = Eigen::Vector3d::UnitX(), l.length_m = 2;
    l.cov_p0_m2 = l.cov_p1_m2 = Eigen::Matrix3d::Identity() * 1e-6;
    m.lines.push_back(l);
    m.tags = k == 1 ? std::vector<std::string>{"kitchen"} : std::vector<std::string>{};
    map.models.push_back(m);
  }
  return map;
}

// Undo of an edit: the before states back.
std::vector<maps::ModelChange> inverse(const std::vector<maps::ModelChange>& changes) {
  std::vector<maps::ModelChange> inv;
  for (auto it = changes.rbegin(); it != changes.rend(); ++it) {
    maps::ModelChange c;
    c.id = it->id;
    c.before = it->after;
    c.after = it->before;
    inv.push_back(c);
  }
  return inv;
}

void expectSameModels(const Map& a, const Map& b) {
  ASSERT_EQ(a.models.size(), b.models.size());
  for (const auto& m : a.models) {
    const int k = b.indexOf(m.id);
    ASSERT_GE(k, 0) << "local model " << m.id;
    const LocalModel& o = b.models[size_t(k)];
    EXPECT_EQ(m.name, o.name);
    EXPECT_EQ(m.tags, o.tags);
    EXPECT_EQ(m.notes, o.notes);
    EXPECT_TRUE(m.T_map_model.isApprox(o.T_map_model, 0));
    ASSERT_EQ(m.surfaces.size(), o.surfaces.size());
    for (size_t j = 0; j < m.surfaces.size(); ++j) {
      EXPECT_EQ(m.surfaces[j].ignored, o.surfaces[j].ignored);
      EXPECT_EQ(m.surfaces[j].label, o.surfaces[j].label);
      EXPECT_EQ(m.surfaces[j].n, o.surfaces[j].n);
    }
    EXPECT_EQ(m.lines.size(), o.lines.size());
  }
}

TEST(MapEdits, EachBuilderChangesOnlyWhatItSays) {
  const Map map = twoViewMap();
  Edit e = maps::renameModel(map, 11, "Küche");
  ASSERT_EQ(e.changes.size(), 1u);
  EXPECT_EQ(e.kind, "rename");
  EXPECT_EQ(e.changes[0].after->name, "Küche");
  EXPECT_EQ(e.changes[0].before->name, "frame-1");
  EXPECT_NE(e.summary.find("frame-1"), std::string::npos);
  EXPECT_EQ(map.models[1].name, "frame-1") << "builders do not change the map";

  e = maps::addTags(map, 11, {"kitchen", "window"});
  EXPECT_EQ(e.changes[0].after->tags, (std::vector<std::string>{"kitchen", "window"})) << "no duplicate tag";
  e = maps::removeTags(map, 11, {"kitchen"});
  EXPECT_TRUE(e.changes[0].after->tags.empty());
  e = maps::setNotes(map, 10, "door left\nsecond line");
  EXPECT_EQ(e.changes[0].after->notes, "door left\nsecond line");

  e = maps::flagFeature(map, 12, FeatureKind::kSurface, 1, true, std::string("person"));
  EXPECT_TRUE(e.changes[0].after->surfaces[1].ignored);
  EXPECT_EQ(e.changes[0].after->surfaces[1].label, "person");
  EXPECT_FALSE(e.changes[0].after->surfaces[0].ignored);
  e = maps::flagFeatures(map, 12, FeatureKind::kSurface, {0, 1}, true, std::nullopt);
  ASSERT_EQ(e.changes.size(), 1u) << "several features of one model: one change";
  EXPECT_TRUE(e.changes[0].after->surfaces[0].ignored && e.changes[0].after->surfaces[1].ignored);
  EXPECT_EQ(e.summary, "ignored 2 surfaces of local model 12");
  EXPECT_INPUT_ERROR(maps::flagFeatures(map, 12, FeatureKind::kSurface, {0, 5}, true, std::nullopt), "local model 12",
                     "surface 5 is out of range");
  e = maps::flagFeature(map, 12, FeatureKind::kLine, 0, std::nullopt, std::string("door edge"));
  EXPECT_FALSE(e.changes[0].after->lines[0].ignored);
  EXPECT_EQ(e.changes[0].after->lines[0].label, "door edge");

  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(1, 2, 3);
  e = maps::reposeModel(map, 10, T);
  EXPECT_TRUE(e.changes[0].after->T_map_model.isApprox(T));
  EXPECT_NE(e.summary.find("3.74"), std::string::npos) << e.summary;  // |(1, 2, 3)| m moved

  e = maps::removeModel(map, 11);
  EXPECT_FALSE(e.changes[0].after.has_value());
  e = maps::addModel(map, map.models[0]);
  EXPECT_EQ(e.changes[0].id, 13) << "a new id: the largest + 1";
  EXPECT_FALSE(e.changes[0].before.has_value());
}

TEST(MapEdits, ImpossibleRequestsSayWhy) {
  const Map map = twoViewMap();
  EXPECT_INPUT_ERROR(maps::renameModel(map, 3, "x"), "local model 3", "is not in the map (its ids: 10, 11, 12)");
  EXPECT_INPUT_ERROR(maps::renameModel(map, 10, ""), "local model 10", "cannot be empty");
  EXPECT_INPUT_ERROR(maps::renameModel(map, 10, "a\nb"), "local model 10", "line break");
  EXPECT_INPUT_ERROR(maps::removeTags(map, 11, {"office"}), "local model 11", "has no tag \"office\" (its tags: kitchen)");
  EXPECT_INPUT_ERROR(maps::addTags(map, 11, {"a,b"}), "local model 11", "comma");
  EXPECT_INPUT_ERROR(maps::flagFeature(map, 10, FeatureKind::kSurface, 2, true, std::nullopt), "local model 10",
                     "surface 2 is out of range (it has 2 surfaces, 0..1)");
  EXPECT_INPUT_ERROR(maps::flagFeature(map, 10, FeatureKind::kLine, -1, true, std::nullopt), "local model 10",
                     "line -1 is out of range");
  EXPECT_INPUT_ERROR(maps::flagFeature(map, 10, FeatureKind::kLine, 0, std::nullopt, std::nullopt), "local model 10",
                     "nothing to change");
  Eigen::Isometry3d squash = Eigen::Isometry3d::Identity();
  squash.linear()(0, 0) = 2;
  EXPECT_INPUT_ERROR(maps::reposeModel(map, 10, squash), "local model 10", "not a rigid transform");
  EXPECT_INPUT_ERROR(maps::mergeModels(map, 10, 10, 40, 30), "local model 10", "into itself");
  EXPECT_INPUT_ERROR(maps::mergeModels(map, 10, 99, 40, 30), "local model 99", "is not in the map");
  Map empty;
  EXPECT_INPUT_ERROR(maps::removeModel(empty, 0), "local model 0", "the map has no local models");
}

// Two views of the same two planes fuse into one model with two surfaces,
// not four; the other model is gone and its tags live on.
TEST(MapEdits, MergeFusesThroughTheMapPoses) {
  Map map = twoViewMap();
  const Edit e = maps::mergeModels(map, 10, 11, 40, 30);
  ASSERT_EQ(e.changes.size(), 2u);
  const LocalModel& fused = *e.changes[0].after;
  EXPECT_EQ(fused.id, 10);
  EXPECT_EQ(fused.name, "frame-0");
  EXPECT_EQ(fused.surfaces.size(), 2u) << "the same planes merge";
  EXPECT_EQ(fused.lines.size(), 1u) << "the same line is kept once";
  EXPECT_EQ(fused.source_frames.size(), 2u);
  ASSERT_EQ(fused.T_model_source.size(), 2u);
  EXPECT_NEAR(fused.T_model_source[1].translation().x(), 0.3, 1e-12) << "the second image's pose in model 10's frame";
  EXPECT_EQ(fused.tags, std::vector<std::string>{"kitchen"});
  EXPECT_FALSE(e.changes[1].after.has_value()) << "model 11 is removed";
  const Map before = map;
  maps::applyChanges(&map, e.changes);
  EXPECT_EQ(map.models.size(), 2u);
  EXPECT_EQ(map.indexOf(11), -1);
  maps::applyChanges(&map, inverse(e.changes));
  expectSameModels(map, before);
}

TEST(MapEdits, UndoOfEveryKindRestoresTheMap) {
  const Map original = twoViewMap();
  Map map = original;
  std::vector<Edit> edits;
  auto doEdit = [&](Edit e) {
    maps::applyChanges(&map, e.changes);
    edits.push_back(std::move(e));
  };
  doEdit(maps::renameModel(map, 10, "hall"));
  doEdit(maps::addTags(map, 10, {"a", "b"}));
  doEdit(maps::flagFeature(map, 11, FeatureKind::kSurface, 0, true, std::string("chair")));
  doEdit(maps::removeModel(map, 12));
  doEdit(maps::addModel(map, original.models[2]));
  doEdit(maps::mergeModels(map, 10, 11, 40, 30));
  EXPECT_EQ(map.models.size(), 2u);
  for (auto it = edits.rbegin(); it != edits.rend(); ++it) maps::applyChanges(&map, inverse(it->changes));
  expectSameModels(map, original);
}

// ------------------------------------------------------- with the database

TEST(MapEditor, EditsUndoAndRedoSurviveReopening) {
  test::TempDir tmp;
  const auto path = tmp / "m.facetmap";
  maps::MapDatabase::create(path, twoViewMap());
  {
    maps::MapEditor ed(maps::MapDatabase::open(path));
    EXPECT_FALSE(ed.canUndo());
    const auto r = ed.apply(maps::renameModel(ed.map(), 11, "kitchen window"));
    EXPECT_EQ(r.kind, "rename");
    EXPECT_FALSE(r.time_utc.empty());
    EXPECT_EQ(ed.map().models[1].name, "kitchen window");
    EXPECT_FALSE(ed.map().models[1].edited_utc.empty()) << "marked as an operator edit with its time";
    ed.apply(maps::flagFeature(ed.map(), 12, FeatureKind::kSurface, 1, true, std::string("person")));
    EXPECT_TRUE(ed.canUndo());
  }
  {
    maps::MapEditor ed(maps::MapDatabase::open(path));  // another process, later
    EXPECT_EQ(ed.map().models[1].name, "kitchen window");
    EXPECT_TRUE(ed.map().models[2].surfaces[1].ignored);
    const auto u = ed.undo();
    ASSERT_TRUE(u.has_value());
    EXPECT_EQ(u->kind, "flag");
    EXPECT_FALSE(ed.map().models[2].surfaces[1].ignored);
    EXPECT_TRUE(ed.canRedo());
  }
  {
    maps::MapEditor ed(maps::MapDatabase::open(path));
    EXPECT_FALSE(ed.map().models[2].surfaces[1].ignored) << "the undo was saved";
    ASSERT_TRUE(ed.redo().has_value());
    EXPECT_TRUE(ed.map().models[2].surfaces[1].ignored);
    EXPECT_FALSE(ed.redo().has_value()) << "nothing more to redo";
    ASSERT_TRUE(ed.undo().has_value());
    // A new edit drops the redo stack.
    ed.apply(maps::setNotes(ed.map(), 10, "new"));
    EXPECT_FALSE(ed.canRedo());
    EXPECT_FALSE(ed.redo().has_value());
  }
  const Map loaded = maps::loadMapDatabase(path);
  EXPECT_EQ(loaded.models[0].notes, "new");
  EXPECT_FALSE(loaded.models[2].surfaces[1].ignored);
  EXPECT_EQ(loaded.models[1].name, "kitchen window");
}

TEST(MapEditor, AReadOnlyMapRefusesEditsAndStaysAsItWas) {
  test::TempDir tmp;
  const auto path = tmp / "ro.facetmap";
  maps::MapDatabase::create(path, twoViewMap());
  ASSERT_EQ(chmod(path.c_str(), 0444), 0);
  const std::vector<uint8_t> before = test::readBytes(path);
  maps::MapEditor ed(maps::MapDatabase::open(path));
  EXPECT_TRUE(ed.database().readOnly());
  EXPECT_INPUT_ERROR(ed.apply(maps::renameModel(ed.map(), 10, "x")), path.string(), "read-only");
  EXPECT_EQ(ed.map().models[0].name, "frame-0") << "a failed edit changes nothing in memory";
  EXPECT_EQ(test::readBytes(path), before);
  chmod(path.c_str(), 0644);
}

}  // namespace
}  // namespace facet
