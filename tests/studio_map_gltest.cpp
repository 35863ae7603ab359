// Facet Studio's map editor: the StudioMap model without a window
// (StudioMap.*: open, filter, edits with undo and redo reaching the file,
// read-only files, bad paths, exports, save as), the map panel rendered
// headless through EGL and compared with a golden PNG (StudioMapGl.*), and
// facet-studio --map (StudioMapBinary.*). Part of studio_gltest.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/params.h"
#include "core/recognition/map_builder.h"
#include "maps/map_database.h"
#include "maps/map_json.h"
#include "render/gl_context.h"
#include "map_samples.h"
#include "studio_test_support.h"
#include "test_support.h"
#include "ui/studio_app.h"
#include "ui/studio_model.h"

namespace facet::ui {
namespace {

namespace fs = std::filesystem;
using facet::test::TempDir;
using facet::test::expectMatchesGolden;
using facet::test::quoted;
using facet::test::runShell;
using recognition::LocalModel;
using recognition::Map;

// [SECTION] a small map by hand: four local models, each a wall, a floor
// and one line, with names, tags and notes to filter on.
Map smallMap() {
  Map map;
  map.camera = {640, 480, 525, 525, 319.5, 239.5};
  map.source = "hand-made";
  const char* names[] = {"Kitchen door", "frame-000057", "Sink", "frame-000120"};
  for (int k = 0; k < 4; ++k) {
    LocalModel m;
    m.id = 3 + 2 * k;  // ids are not indices
    m.name = names[k];
    m.T_map_model.translation() = Eigen::Vector3d(0.3 * k, 0, 0);
    m.source_frames = {"frame-" + std::to_string(k)};
    m.T_model_source = {Eigen::Isometry3d::Identity()};
    const Eigen::Vector3d shift(-0.3 * k, 0, 0);
    m.surfaces.push_back(test::planeSurface(Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0, 3) + shift));
    m.surfaces.push_back(test::planeSurface(Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 1.2, 2) + shift));
    recognition::ModelLine l;
    l.p0_m = Eigen::Vector3d(-1, 1.2, 3) + shift, l.p1_m = Eigen::Vector3d(1, 1.2, 3) + shift;
    l.direction = Eigen::Vector3d::UnitX(), l.length_m = 2;
    l.cov_p0_m2 = l.cov_p1_m2 = Eigen::Matrix3d::Identity() * 1e-6;
    m.lines.push_back(l);
    if (k == 1) m.tags = {"Window", "east"};
    if (k == 2) m.notes = "tap drips; the window is left of it";
    if (k == 3) m.edited_utc = "2026-12-01T10:00:00Z";
    map.models.push_back(m);
  }
  return map;
}

fs::path createSmallMap(const fs::path& path) {
  maps::MapDatabase::create(path, smallMap());
  return path;
}

std::string fileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class StudioMapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = createSmallMap(tmp_ / "small.facetmap");
    ASSERT_TRUE(map_.openMap(path_)) << map_.lastMessage();
  }
  const LocalModel& model(int id) const { return map_.map()->models[size_t(map_.map()->indexOf(id))]; }
  TempDir tmp_;
  fs::path path_;
  StudioMap map_;
};

// [SECTION] the model, no window

TEST(StudioMap, StartsEmptyAndRefusesEditsWithAMessage) {
  StudioMap m;
  EXPECT_FALSE(m.hasMap());
  EXPECT_EQ(m.map(), nullptr);
  EXPECT_TRUE(m.filteredModels().empty());
  EXPECT_FALSE(m.canUndo());
  EXPECT_FALSE(m.rename(1, "x"));
  EXPECT_TRUE(m.lastFailed());
  EXPECT_EQ(m.lastMessage(), "no map is open");
  EXPECT_FALSE(m.undo());
  EXPECT_FALSE(m.exportJson("/tmp/never.json"));
  EXPECT_FALSE(m.selectModel(3));
}

TEST_F(StudioMapTest, OpensFiltersAndSelects) {
  EXPECT_EQ(map_.map()->models.size(), 4u);
  EXPECT_FALSE(map_.readOnly());
  EXPECT_FALSE(map_.canUndo());
  EXPECT_EQ(map_.lastMessage(), "opened small.facetmap: 4 local models");
  EXPECT_EQ(map_.filteredModels(), (std::vector<int>{3, 5, 7, 9}));
  map_.setFilter("FRAME");  // names, any case
  EXPECT_EQ(map_.filteredModels(), (std::vector<int>{5, 9}));
  map_.setFilter("window");  // a tag ("Window") and the notes of 7
  EXPECT_EQ(map_.filteredModels(), (std::vector<int>{5, 7}));
  map_.setFilter("9");  // the id
  EXPECT_EQ(map_.filteredModels(), (std::vector<int>{9}));
  map_.setFilter("nothing like it");
  EXPECT_TRUE(map_.filteredModels().empty());
  map_.setFilter("");
  EXPECT_EQ(map_.filteredModels().size(), 4u);

  EXPECT_TRUE(map_.selectModel(7));
  ASSERT_NE(map_.selected(), nullptr);
  EXPECT_EQ(map_.selected()->name, "Sink");
  EXPECT_FALSE(map_.selectModel(4));  // not an id of the map
  EXPECT_EQ(map_.selectedId(), 7);
  EXPECT_NE(map_.lastMessage().find("local model 4"), std::string::npos) << map_.lastMessage();
  EXPECT_TRUE(map_.selectModel(-1));
  EXPECT_EQ(map_.selected(), nullptr);
}

TEST_F(StudioMapTest, RenameUndoRedoReachTheFile) {
  const uint64_t v0 = map_.version();
  ASSERT_TRUE(map_.rename(5, "Window wall")) << map_.lastMessage();
  EXPECT_FALSE(map_.lastFailed());
  EXPECT_NE(map_.lastMessage().find("Window wall"), std::string::npos) << map_.lastMessage();
  EXPECT_EQ(model(5).name, "Window wall");
  EXPECT_FALSE(model(5).edited_utc.empty());
  EXPECT_NE(map_.version(), v0);
  EXPECT_TRUE(map_.canUndo());
  EXPECT_FALSE(map_.canRedo());
  // Committed: another reader of the file sees it.
  EXPECT_EQ(maps::loadMapDatabase(path_).models[1].name, "Window wall");

  ASSERT_TRUE(map_.undo()) << map_.lastMessage();
  EXPECT_EQ(map_.lastMessage().rfind("undid: ", 0), 0u) << map_.lastMessage();
  EXPECT_EQ(model(5).name, "frame-000057");
  EXPECT_EQ(maps::loadMapDatabase(path_).models[1].name, "frame-000057");
  EXPECT_FALSE(map_.canUndo());
  EXPECT_TRUE(map_.canRedo());
  EXPECT_FALSE(map_.undo());
  EXPECT_EQ(map_.lastMessage(), "nothing to undo");

  ASSERT_TRUE(map_.redo()) << map_.lastMessage();
  EXPECT_EQ(map_.lastMessage().rfind("redid: ", 0), 0u) << map_.lastMessage();
  EXPECT_EQ(model(5).name, "Window wall");
  EXPECT_FALSE(map_.redo());

  // A refused edit (empty name) changes nothing and says why.
  EXPECT_FALSE(map_.rename(5, ""));
  EXPECT_TRUE(map_.lastFailed());
  EXPECT_NE(map_.lastMessage().find("empty"), std::string::npos) << map_.lastMessage();
  EXPECT_EQ(model(5).name, "Window wall");
}

TEST_F(StudioMapTest, NotesTagsReposeRemoveAndMergeAreUndoable) {
  ASSERT_TRUE(map_.setNotes(3, "two lines\nof notes")) << map_.lastMessage();
  EXPECT_EQ(model(3).notes, "two lines\nof notes");
  EXPECT_EQ(map_.lastMessage().find('\n'), std::string::npos) << "the message is one line";
  ASSERT_TRUE(map_.addTag(3, "door")) << map_.lastMessage();
  EXPECT_EQ(model(3).tags, std::vector<std::string>{"door"});
  EXPECT_FALSE(map_.removeTag(3, "nope"));
  ASSERT_TRUE(map_.removeTag(5, "east")) << map_.lastMessage();
  EXPECT_EQ(model(5).tags, std::vector<std::string>{"Window"});
  Eigen::Isometry3d T = model(7).T_map_model;
  T.translation() = Eigen::Vector3d(1, 2, 3);
  ASSERT_TRUE(map_.repose(7, T)) << map_.lastMessage();
  EXPECT_TRUE(model(7).T_map_model.translation().isApprox(Eigen::Vector3d(1, 2, 3)));

  map_.selectModel(9);
  ASSERT_TRUE(map_.remove(9)) << map_.lastMessage();
  EXPECT_EQ(map_.map()->indexOf(9), -1);
  EXPECT_EQ(map_.selectedId(), -1) << "a removed model is no longer selected";
  ASSERT_TRUE(map_.undo());
  EXPECT_NE(map_.map()->indexOf(9), -1);

  map_.selectModel(5);
  ASSERT_TRUE(map_.merge(3, 5)) << map_.lastMessage();
  EXPECT_EQ(map_.map()->models.size(), 3u);
  EXPECT_EQ(map_.map()->indexOf(5), -1);
  EXPECT_EQ(map_.selectedId(), 3) << "the kept model is selected after a merge";
  EXPECT_GE(model(3).surfaces.size(), 2u);
  EXPECT_FALSE(map_.merge(3, 3));

  // Everything back, in reverse: merge, repose, untag, tag, then notes (the
  // undone remove was on the redo stack, which the merge dropped).
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(map_.undo()) << i << ": " << map_.lastMessage();
  EXPECT_EQ(map_.map()->models.size(), 4u);
  EXPECT_EQ(model(3).notes, "two lines\nof notes");
  ASSERT_TRUE(map_.undo());
  EXPECT_TRUE(model(3).notes.empty());
  EXPECT_EQ(model(5).tags, (std::vector<std::string>{"Window", "east"}));
  EXPECT_TRUE(model(7).T_map_model.translation().isApprox(Eigen::Vector3d(0.6, 0, 0)));
  EXPECT_FALSE(map_.canUndo());
}

TEST_F(StudioMapTest, AReadOnlyFileRefusesEditsAndStaysUnchanged) {
  map_.closeMap();
  ASSERT_EQ(::chmod(path_.c_str(), 0444), 0);
  const std::string before = fileBytes(path_);
  ASSERT_TRUE(map_.openMap(path_)) << map_.lastMessage();
  EXPECT_TRUE(map_.readOnly());
  EXPECT_NE(map_.lastMessage().find("read-only"), std::string::npos) << map_.lastMessage();
  EXPECT_FALSE(map_.rename(3, "changed"));
  EXPECT_TRUE(map_.lastFailed());
  EXPECT_NE(map_.lastMessage().find("read-only"), std::string::npos) << map_.lastMessage();
  EXPECT_FALSE(map_.remove(3));
  EXPECT_FALSE(map_.addTag(3, "x"));
  EXPECT_FALSE(map_.canUndo());
  EXPECT_FALSE(map_.undo());
  EXPECT_EQ(model(3).name, "Kitchen door");
  EXPECT_EQ(fileBytes(path_), before) << "a read-only map file must not change";
  // Save as gives an editable copy; the original stays as it was.
  ASSERT_TRUE(map_.saveAs(tmp_ / "copy.facetmap")) << map_.lastMessage();
  EXPECT_FALSE(map_.readOnly());
  EXPECT_TRUE(map_.rename(3, "changed")) << map_.lastMessage();
  EXPECT_EQ(maps::loadMapDatabase(tmp_ / "copy.facetmap").models[0].name, "changed");
  EXPECT_EQ(fileBytes(path_), before);
  ::chmod(path_.c_str(), 0644);
}

TEST_F(StudioMapTest, ABadPathKeepsThePreviousMap) {
  map_.selectModel(7);
  const Map* before = map_.map();
  EXPECT_FALSE(map_.openMap(tmp_ / "no-such.facetmap"));
  EXPECT_TRUE(map_.lastFailed());
  EXPECT_NE(map_.lastMessage().find("no-such.facetmap"), std::string::npos) << map_.lastMessage();
  EXPECT_NE(map_.lastMessage().find("previous map stays open"), std::string::npos) << map_.lastMessage();
  EXPECT_EQ(map_.map(), before);
  EXPECT_EQ(map_.path(), path_);
  EXPECT_EQ(map_.selectedId(), 7);
  EXPECT_EQ(map_.requestedPath(), tmp_ / "no-such.facetmap");  // the panel keeps what was typed
  // Not a map database at all.
  facet::test::writeText(tmp_ / "text.facetmap", "hello\n");
  EXPECT_FALSE(map_.openMap(tmp_ / "text.facetmap"));
  EXPECT_EQ(map_.map()->models.size(), 4u);
  EXPECT_FALSE(map_.openMap(""));
  EXPECT_TRUE(map_.openMap(path_));
  EXPECT_FALSE(map_.lastFailed());
}

TEST_F(StudioMapTest, ExportsGltfAndJsonAndSavesAs) {
  ASSERT_TRUE(map_.rename(3, "Door")) << map_.lastMessage();
  ASSERT_TRUE(map_.exportGltf(tmp_ / "out.gltf")) << map_.lastMessage();
  EXPECT_GT(fs::file_size(tmp_ / "out.gltf"), 1000u);
  EXPECT_NE(fileBytes(tmp_ / "out.gltf").find("\"Door\""), std::string::npos);
  ASSERT_TRUE(map_.exportJson(tmp_ / "out.json")) << map_.lastMessage();
  const Map json = maps::importMapJson(tmp_ / "out.json");
  ASSERT_EQ(json.models.size(), 4u);
  EXPECT_EQ(json.models[0].name, "Door");
  EXPECT_FALSE(fs::exists(tmp_ / "out.json.tmp"));
  EXPECT_FALSE(map_.exportJson(tmp_ / "no-dir" / "x.json"));
  EXPECT_NE(map_.lastMessage().find("x.json"), std::string::npos) << map_.lastMessage();

  EXPECT_FALSE(map_.saveAs(path_)) << "saving over the open file is refused";
  ASSERT_TRUE(map_.saveAs(tmp_ / "saved.facetmap")) << map_.lastMessage();
  EXPECT_EQ(map_.path(), tmp_ / "saved.facetmap");
  EXPECT_FALSE(map_.canUndo()) << "the copy starts its own history";
  EXPECT_EQ(maps::loadMapDatabase(tmp_ / "saved.facetmap").models[0].name, "Door");
}

// [SECTION] the map panel through EGL, against a golden

TEST(StudioMapGl, MapPanelWithASelectedModelMatchesTheGolden) {
  // A fixed path: the panel shows it (path field, export defaults).
  const fs::path dir = fs::temp_directory_path() / "facet-studio-map-golden";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path path = createSmallMap(dir / "small.facetmap");
  StudioModel model;
  ASSERT_TRUE(model.map().openMap(path)) << model.map().lastMessage();
  model.view().left = LeftPanel::Map;
  ASSERT_TRUE(model.map().selectModel(5));
  StudioOptions o = facet::test::headlessOptions(4);
  RUN_HEADLESS_OR_SKIP(r, model, o);
  fs::remove_all(dir);
  const cv::Mat& shot = r.last_frame_bgr;
  ASSERT_EQ(shot.size(), cv::Size(1280, 800));
facet::test::saveForInspection(shot, "studio-map.png");
  // The map panel fills most of the left column once a map is open.
  const cv::Rect panel = r.map_panel_rect_px;
  EXPECT_EQ(panel.x, 0);
  EXPECT_GT(panel.height, 800 / 2) << panel;
  EXPECT_LT(panel.br().y, 800);
  // Only the panel: the status bar's frame time changes from run to run.
  expectMatchesGolden(shot(panel).clone(), "studio_map_panel.png");
}

// Real data: a map of three 7-Scenes frames beside their recording. The
// numbers in the panel follow the feature extractor, so this one is checked
// loosely and saved for a look (studio-map-7scenes.png), not held to a golden.
TEST(StudioMapGl, SevenScenesMapBesideItsRecording) {
  const fs::path dir = facet::test::kitchenDir();
  FACET_SKIP_WITHOUT_DATA(dir);
  const std::unique_ptr<Recording> rec = facet::openRecording(dir, facet::test::kitchenOptions());
  recognition::FrameProcessorOptions processing = recognition::frameProcessorOptionsFromParams(ParamSet(), "HSV16S");
  processing.map_extras = true;
  recognition::MapBuildOptions build;
  build.selection = "list";
  build.frames = {0, 150, 300};
  build.fuse_radius_m = 0;
  TempDir tmp;
  maps::MapDatabase::create(tmp / "kitchen.facetmap", recognition::buildMap(*rec, processing, build));

  StudioModel model;
  ASSERT_TRUE(model.openRecording(dir, facet::test::kitchenOptions())) << model.openError();
  model.view().left = LeftPanel::Map;
  ASSERT_TRUE(model.map().openMap(tmp / "kitchen.facetmap")) << model.map().lastMessage();
  ASSERT_EQ(model.map().map()->models.size(), 3u);
  ASSERT_TRUE(model.map().selectModel(model.map().map()->models[1].id));
  ASSERT_TRUE(model.map().addTag(model.map().selectedId(), "table"));
  StudioOptions o = facet::test::headlessOptions(4);
  RUN_HEADLESS_OR_SKIP(r, model, o);
  const cv::Mat& shot = r.last_frame_bgr;
  ASSERT_EQ(shot.size(), cv::Size(1280, 800));
facet::test::saveForInspection(shot, "studio-map-7scenes.png");
  // The panel is drawn (text on the panel background), and the 3-D view
  // keeps the size the recording tests ask for.
  cv::Scalar mean, stddev;
  cv::meanStdDev(shot(r.map_panel_rect_px), mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 30.0) << "the map panel looks blank";
  EXPECT_GT(r.viewport_rect_px.area(), 1280 * 800 / 3) << r.viewport_rect_px;
}

// [SECTION] facet-studio --map


TEST(StudioMapBinary, MapArgumentOpensTheMapOrSaysWhyAndRunsOn) {
  TempDir tmp;
  const fs::path path = createSmallMap(tmp / "small.facetmap");
  const std::string exe = quoted(FACET_STUDIO_EXE);
  const fs::path err = tmp / "err.txt";
  int code = runShell(exe + " --map " + quoted(tmp / "missing.facetmap") +
                      " --backend egl --frames 2 --screenshot " + quoted(tmp / "bad.png") + " 2>" + quoted(err));
  if (code == 4) GTEST_SKIP() << "EGL unavailable: " << fileBytes(err);
  EXPECT_EQ(code, 0) << fileBytes(err);
  EXPECT_NE(fileBytes(err).find("missing.facetmap"), std::string::npos) << fileBytes(err);
  code = runShell(exe + " --map " + quoted(path) + " --backend egl --frames 2 --screenshot " +
                  quoted(tmp / "good.png") + " 2>" + quoted(err));
  EXPECT_EQ(code, 0) << fileBytes(err);
  EXPECT_EQ(fileBytes(err).find("could not open"), std::string::npos) << fileBytes(err);
  EXPECT_FALSE(cv::imread((tmp / "good.png").string()).empty());
}

}  // namespace
}  // namespace facet::ui
