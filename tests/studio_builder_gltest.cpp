// Facet Studio's local model builder, settings and the frame's feature
// overlay: StudioBuilder / StudioMap's new commands and the parameter set
// without a window (StudioBuilder.*; the 7-Scenes ones skip without
// ../shared/data), and the Builder and Settings panels rendered headless
// through EGL (StudioBuilderGl.*). Part of studio_gltest.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "core/params.h"
#include "core/recognition/map_builder.h"
#include "map_samples.h"
#include "maps/map_database.h"
#include "render/gl_context.h"
#include "studio_test_support.h"
#include "test_support.h"
#include "ui/frame_images.h"
#include "ui/studio_app.h"
#include "ui/studio_builder.h"
#include "ui/studio_model.h"

namespace facet::ui {
namespace {

namespace fs = std::filesystem;
using facet::test::TempDir;
using facet::test::expectMatchesGolden;
using facet::test::saveForInspection;
using recognition::LocalModel;
using recognition::Map;

using facet::test::kitchenDir;
using facet::test::kitchenOptions;
#define SKIP_WITHOUT_KITCHEN() FACET_SKIP_WITHOUT_DATA(kitchenDir())

// A hand-made map: two local models with two surfaces and one line each.
Map handMap(const PinholeIntrinsics& camera = {}) {
  Map map;
  map.camera = camera;
  map.source = "hand-made";
  for (int k = 0; k < 2; ++k) {
    LocalModel m;
    m.id = 4 + k;
    m.name = k == 0 ? "Door" : "Sink";
    m.source_frames = {"frame-" + std::to_string(k)};
    m.T_model_source = {Eigen::Isometry3d::Identity()};
    m.surfaces.push_back(test::planeSurface(Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0, 3)));
    m.surfaces.push_back(test::planeSurface(Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 1.2, 2)));
    recognition::ModelLine l;
    l.p0_m = Eigen::Vector3d(-1, 1.2, 3), l.p1_m = Eigen::Vector3d(1, 1.2, 3);
    l.direction = Eigen::Vector3d::UnitX(), l.length_m = 2;
    l.cov_p0_m2 = l.cov_p1_m2 = Eigen::Matrix3d::Identity() * 1e-6;
    m.lines.push_back(l);
    map.models.push_back(m);
  }
  map.params = {{"planes.min_pixels", 900}};
  return map;
}

// The studio with the kitchen recording open and an empty map of its camera.
class StudioBuilderKitchen : public ::testing::Test {
 protected:
  void SetUp() override {
    SKIP_WITHOUT_KITCHEN();
    ASSERT_TRUE(model_.openRecording(kitchenDir(), kitchenOptions())) << model_.openError();
    ASSERT_TRUE(builder_.createEmptyMap(model_, tmp_ / "kitchen.facetmap")) << builder_.lastMessage();
    ASSERT_TRUE(model_.map().hasMap());
    ASSERT_TRUE(model_.map().map()->models.empty());
  }
  TempDir tmp_;
  StudioModel model_;
  StudioBuilder builder_;
};

// [SECTION] the model, no window

TEST_F(StudioBuilderKitchen, AddsTheCurrentFrameWithItsAnnotationsAndUndoes) {
  model_.setFrame(700);
  ModelAnnotations notes;
  notes.name = "Sink corner";
  notes.tags = "kitchen, east ,kitchen";
  notes.notes = "tap on the left";
  ASSERT_TRUE(builder_.addCurrentFrame(model_, notes)) << builder_.lastMessage();
  EXPECT_TRUE(model_.jobs().busy());
  model_.jobs().wait();
  ASSERT_FALSE(model_.jobs().lastFailed()) << model_.jobs().lastMessage();
  ASSERT_EQ(model_.map().map()->models.size(), 1u);
  const LocalModel& m = model_.map().map()->models[0];
  EXPECT_EQ(m.name, "Sink corner");
  EXPECT_EQ(m.tags, (std::vector<std::string>{"kitchen", "east"}));
  EXPECT_EQ(m.notes, "tap on the left");
  EXPECT_EQ(m.source_frames.size(), 1u);
  EXPECT_GT(m.surfaces.size(), 3u);
  EXPECT_FALSE(m.thumbnail_jpeg.empty()) << "map extras (thumbnail, outlines) were not built";
  const auto& T = model_.recording()->info(700).T_world_camera;
  ASSERT_TRUE(T);
  EXPECT_LT((m.T_map_model.translation() - T->translation()).norm(), 1e-9)
      << "the model sits at the frame's pose";
  EXPECT_EQ(model_.map().selectedId(), m.id) << "the new model becomes the selection";
  // In the file, and undoable.
  EXPECT_EQ(maps::loadMapDatabase(model_.map().path()).models.size(), 1u);
  ASSERT_TRUE(model_.map().undo()) << model_.map().lastMessage();
  EXPECT_TRUE(model_.map().map()->models.empty());
  EXPECT_TRUE(maps::loadMapDatabase(model_.map().path()).models.empty());
}

TEST_F(StudioBuilderKitchen, FusesFramesOfOneViewpoint) {
  ASSERT_TRUE(builder_.addFrameList(model_, "700, 702")) << builder_.lastMessage();
  model_.jobs().wait();
  ASSERT_FALSE(model_.jobs().lastFailed()) << model_.jobs().lastMessage();
  ASSERT_EQ(model_.map().map()->models.size(), 1u);
  const LocalModel& m = model_.map().map()->models[0];
  EXPECT_EQ(m.source_frames.size(), 2u);
  EXPECT_EQ(m.T_model_source.size(), 2u);
  // current +- k: the current frame first (the reference), then its neighbours.
  EXPECT_EQ(StudioBuilder::framesAround(700, 1, 2, 1000), (std::vector<int>{700, 698, 702}));
  EXPECT_EQ(StudioBuilder::framesAround(0, 2, 1, 1000), (std::vector<int>{0, 1, 2}));
}

TEST_F(StudioBuilderKitchen, RefusesBadFrameListsAndBusyJobs) {
  EXPECT_FALSE(builder_.addFrameList(model_, "700,abc"));
  EXPECT_NE(builder_.lastMessage().find("abc"), std::string::npos) << builder_.lastMessage();
  EXPECT_FALSE(builder_.addFrameList(model_, "5000"));
  EXPECT_NE(builder_.lastMessage().find("out of range"), std::string::npos) << builder_.lastMessage();
  std::vector<int> frames;
  std::string error;
  ASSERT_TRUE(StudioBuilder::parseFrameList("3, 10-12", 1000, &frames, &error)) << error;
  EXPECT_EQ(frames, (std::vector<int>{3, 10, 11, 12}));
  EXPECT_FALSE(model_.jobs().busy());
  // One job at a time.
  ASSERT_TRUE(builder_.addCurrentFrame(model_));
  EXPECT_FALSE(builder_.addCurrentFrame(model_));
  EXPECT_NE(builder_.lastMessage().find("wait"), std::string::npos) << builder_.lastMessage();
  model_.jobs().wait();
  EXPECT_EQ(model_.map().map()->models.size(), 1u);
}

// Three frames of the kitchen copied without one pose file.
TEST(StudioBuilder, FramesWithoutPosesAreRefusedWithAMessage) {
  SKIP_WITHOUT_KITCHEN();
  TempDir tmp;
  const fs::path dir = tmp / "three";
  fs::create_directories(dir);
  for (const fs::directory_entry& e : fs::directory_iterator(kitchenDir())) {
    const std::string name = e.path().filename().string();
    const bool wanted = name.rfind("frame-00000", 0) == 0 && name[11] <= '2';
    if ((wanted || name.find("frame-") != 0) && e.is_regular_file() && name != "frame-000001.pose.txt")
      fs::copy_file(e.path(), dir / name);
  }
  StudioModel model;
  ASSERT_TRUE(model.openRecording(dir, kitchenOptions())) << model.openError();
  ASSERT_EQ(model.frameCount(), 3u);
  ASSERT_FALSE(model.recording()->info(1).T_world_camera);
  StudioBuilder builder;
  ASSERT_TRUE(builder.createEmptyMap(model, tmp / "m.facetmap")) << builder.lastMessage();
  EXPECT_FALSE(builder.addFrames(model, {0, 1}));
  EXPECT_NE(builder.lastMessage().find("frame 1 has no pose"), std::string::npos) << builder.lastMessage();
  EXPECT_FALSE(model.jobs().busy()) << "a refused command starts nothing";
  EXPECT_TRUE(model.map().map()->models.empty());
}

TEST_F(StudioBuilderKitchen, AnotherCameraIsRefused) {
  PinholeIntrinsics other;
  other.width = 320, other.height = 240, other.fx = other.fy = 260, other.cx = 159.5, other.cy = 119.5;
  ASSERT_TRUE(model_.map().createMap(tmp_ / "other.facetmap", handMap(other))) << model_.map().lastMessage();
  const size_t before = model_.map().map()->models.size();
  EXPECT_FALSE(builder_.addCurrentFrame(model_));
  EXPECT_NE(builder_.lastMessage().find("camera"), std::string::npos) << builder_.lastMessage();
  EXPECT_NE(StudioBuilder::cannotAddReason(model_).find("320x240"), std::string::npos);
  EXPECT_FALSE(model_.jobs().busy());
  EXPECT_EQ(model_.map().map()->models.size(), before);
}

TEST(StudioBuilder, IgnoreAndLabelFeaturesAreUndoableEdits) {
  TempDir tmp;
  StudioModel model;
  ASSERT_TRUE(model.map().createMap(tmp / "hand.facetmap", handMap())) << model.map().lastMessage();
  StudioMap& map = model.map();
  EXPECT_FALSE(map.createMap(tmp / "hand.facetmap", handMap())) << "the open map is never replaced";
  EXPECT_FALSE(map.createMap(tmp / "hand.facetmap", handMap(), true));
  ASSERT_TRUE(map.setFeatureIgnored(5, maps::FeatureKind::kSurface, {1}, true)) << map.lastMessage();
  ASSERT_TRUE(map.setFeatureLabel(5, maps::FeatureKind::kLine, 0, "fridge edge")) << map.lastMessage();
  auto model5 = [&](const Map& m) { return m.models[size_t(m.indexOf(5))]; };
  EXPECT_TRUE(model5(*map.map()).surfaces[1].ignored);
  EXPECT_FALSE(model5(*map.map()).surfaces[0].ignored);
  EXPECT_EQ(model5(*map.map()).lines[0].label, "fridge edge");
  const Map on_disk = maps::loadMapDatabase(map.path());
  EXPECT_TRUE(model5(on_disk).surfaces[1].ignored);
  ASSERT_TRUE(map.undo());
  EXPECT_EQ(model5(*map.map()).lines[0].label, "");
  ASSERT_TRUE(map.undo());
  EXPECT_FALSE(model5(*map.map()).surfaces[1].ignored);
  EXPECT_FALSE(model5(maps::loadMapDatabase(map.path())).surfaces[1].ignored);
  // Refusals leave the map unchanged and say why.
  const uint64_t v = map.version();
  EXPECT_FALSE(map.setFeatureIgnored(5, maps::FeatureKind::kSurface, {7}, true));
  EXPECT_FALSE(map.lastMessage().empty());
  EXPECT_FALSE(map.setFeatureIgnored(99, maps::FeatureKind::kLine, {0}, true));
  EXPECT_EQ(map.version(), v);
}

TEST(StudioBuilder, OpeningAMapAppliesItsBuildParameters) {
  TempDir tmp;
  StudioModel model;
  ASSERT_TRUE(model.setParam("lines.max_lines", 12));
  const uint64_t v0 = model.paramsVersion();
  ASSERT_TRUE(model.map().createMap(tmp / "hand.facetmap", handMap())) << model.map().lastMessage();
  EXPECT_FALSE(StudioBuilder::paramsUnlikeMap(model).empty()) << "planes.min_pixels differs before the sync";
  model.sync();
  EXPECT_TRUE(StudioBuilder::paramsUnlikeMap(model).empty());
  EXPECT_GT(model.paramsVersion(), v0);
  EXPECT_EQ(model.params().get("planes.min_pixels"), 900);
  EXPECT_EQ(model.params().get("lines.max_lines"), paramSpec("lines.max_lines").default_value);
  EXPECT_NE(model.paramsOrigin().find("hand.facetmap"), std::string::npos) << model.paramsOrigin();
  // Edits of the open map do not reset the operator's changes.
  ASSERT_TRUE(model.setParam("planes.min_pixels", 1200));
  ASSERT_TRUE(model.map().rename(4, "Front door"));
  model.sync();
  EXPECT_EQ(model.params().get("planes.min_pixels"), 1200);
  EXPECT_EQ(StudioBuilder::paramsUnlikeMap(model), (std::vector<std::string>{"planes.min_pixels"}));
  // A map that stored no build values keeps the session's.
  Map bare = handMap();
  bare.params.clear();
  ASSERT_TRUE(model.map().createMap(tmp / "bare.facetmap", bare)) << model.map().lastMessage();
  model.sync();
  EXPECT_EQ(model.params().get("planes.min_pixels"), 1200);
}

TEST(StudioBuilder, SetParamRefusesOutOfRangeValues) {
  StudioModel model;
  const uint64_t v0 = model.paramsVersion();
  std::string error;
  EXPECT_FALSE(model.setParam("planes.cell_size_px", 999, &error));
  EXPECT_NE(error.find("outside"), std::string::npos) << error;
  EXPECT_EQ(model.paramsVersion(), v0);
  EXPECT_EQ(model.params().get("planes.cell_size_px"), paramSpec("planes.cell_size_px").default_value);
  EXPECT_FALSE(model.setParam("planes.no_such_thing", 1, &error));
  EXPECT_TRUE(model.setParam("planes.cell_size_px", 8, &error)) << error;
  EXPECT_GT(model.paramsVersion(), v0);
  model.resetParams();
  EXPECT_EQ(model.params().get("planes.cell_size_px"), paramSpec("planes.cell_size_px").default_value);
}

TEST(StudioBuilder, BuildMapStopsEarlyWhenTheProgressCallbackThrows) {
  SKIP_WITHOUT_KITCHEN();
  const auto rec = facet::openRecording(kitchenDir(), kitchenOptions());
  recognition::MapBuildOptions mo;
  mo.selection = "every";
  mo.every_n = 1;
  mo.first = 0, mo.last = 59;
  mo.threads = 2;
  const auto processing = recognition::frameProcessorOptionsFromParams(ParamSet(), "HSV16S");
  std::atomic<size_t> calls{0};
  struct Stop {};
  EXPECT_THROW(recognition::buildMap(*rec, processing, mo,
                                     [&](size_t, size_t) {
                                       if (++calls >= 3) throw Stop{};
                                     }),
               Stop);
  EXPECT_LE(calls.load(), 5u) << "frames went on being processed after the callback threw";
}

TEST(StudioBuilder, TheFeatureOverlayFollowsTheFrameAndTheParameters) {
  SKIP_WITHOUT_KITCHEN();
  StudioModel model;
  FeatureOverlay overlay;
  EXPECT_TRUE(overlay.update(model));
  EXPECT_FALSE(overlay.error().empty()) << "no recording: says so";
  ASSERT_TRUE(model.openRecording(kitchenDir(), kitchenOptions())) << model.openError();
  model.setFrame(300);
  ASSERT_TRUE(overlay.update(model));
  ASSERT_TRUE(overlay.error().empty()) << overlay.error();
  const int segments = overlay.segmentCount();
  EXPECT_GT(segments, 5);
  EXPECT_GT(overlay.lineCount(), 3);
  EXPECT_GT(overlay.extractMs(), 0.0);
  ASSERT_EQ(overlay.image().size(), model.frame()->depth_raw.size());
  EXPECT_FALSE(overlay.update(model)) << "nothing changed: no recomputation";
  // A plane parameter: far fewer segments when they need 30x the pixels.
  const double min_px = model.params().get("planes.min_pixels");
  ASSERT_TRUE(
      model.setParam("planes.min_pixels", std::min(paramSpec("planes.min_pixels").max_value, min_px * 30)));
  ASSERT_TRUE(overlay.update(model));
  EXPECT_LT(overlay.segmentCount(), segments);
  model.setFrame(301);
  EXPECT_TRUE(overlay.update(model));
}

// Builds from 60 frames; cancelled after a few, the file is never written
// and the open map stays.
TEST_F(StudioBuilderKitchen, ACancelledBuildWritesNothing) {
  const fs::path before = model_.map().path();
  MapBuildForm form;
  form.selection = "every";
  form.every_n = 1;
  form.first = 0, form.last = 59;
  form.out_path = tmp_ / "built.facetmap";
  ASSERT_TRUE(builder_.buildMap(model_, form)) << builder_.lastMessage();
  size_t done_at_cancel = 0, total = 0;
  for (int i = 0; i < 2000 && model_.jobs().busy(); ++i) {
    const JobProgress* p = model_.jobs().progress();
    if (p && p->done() >= 2) {
      done_at_cancel = p->done(), total = p->total();
      EXPECT_NE(p->stage().find(" of 60"), std::string::npos) << p->stage();
      model_.jobs().cancel();
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(total, 60u);
  ASSERT_LT(done_at_cancel, total);
  const auto t0 = std::chrono::steady_clock::now();
  model_.jobs().wait();
  const double wait_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(model_.jobs().lastMessage().find("cancelled"), std::string::npos) << model_.jobs().lastMessage();
  EXPECT_LT(wait_s, 5.0) << "the build went on after Cancel";
  EXPECT_FALSE(fs::exists(form.out_path));
  EXPECT_FALSE(fs::exists(fs::path(form.out_path.string() + ".tmp")));
  EXPECT_EQ(model_.map().path(), before);
}

TEST_F(StudioBuilderKitchen, ABuildRunsToTheEndAndOpensTheMap) {
  ASSERT_TRUE(model_.setParam("lines.max_lines", 20));
  MapBuildForm form;
  form.selection = "list";
  form.frame_list = "0,150,300";
  form.fuse_radius_m = 0;
  form.out_path = tmp_ / "built.facetmap";
  // Refused before any work: the output exists (unless replacing).
  maps::saveMapDatabase(handMap(), tmp_ / "taken.facetmap");
  MapBuildForm taken = form;
  taken.out_path = tmp_ / "taken.facetmap";
  EXPECT_FALSE(builder_.buildMap(model_, taken));
  EXPECT_NE(builder_.lastMessage().find("exists"), std::string::npos) << builder_.lastMessage();
  ASSERT_TRUE(builder_.buildMap(model_, form)) << builder_.lastMessage();
  size_t max_done = 0, total = 0;
  while (model_.jobs().busy()) {
    if (const JobProgress* p = model_.jobs().progress())
      max_done = std::max(max_done, p->done()), total = p->total();
    if (model_.jobs().poll()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  model_.jobs().wait();
  ASSERT_FALSE(model_.jobs().lastFailed()) << model_.jobs().lastMessage();
  EXPECT_EQ(total, 3u);
  EXPECT_GE(max_done, 2u);  // the last step may end between two looks
  EXPECT_NE(model_.jobs().lastMessage().find("3 local models from 3 frames"), std::string::npos)
      << model_.jobs().lastMessage();
  EXPECT_EQ(model_.map().path(), form.out_path);
  ASSERT_EQ(model_.map().map()->models.size(), 3u);
  const Map on_disk = maps::loadMapDatabase(form.out_path);
  ASSERT_EQ(on_disk.models.size(), 3u);
  bool stored = false;
  for (const auto& [name, value] : on_disk.params)
    if (name == "lines.max_lines") stored = value == 20;
  EXPECT_TRUE(stored) << "the build parameters are stored with the map";
  model_.sync();
  EXPECT_EQ(model_.params().get("lines.max_lines"), 20);
  EXPECT_NE(model_.paramsOrigin().find("built.facetmap"), std::string::npos);
}

// [SECTION] the panels through EGL

// The left column above the status bar (tileDisplay in studio_app.cpp).
cv::Rect leftColumn(const cv::Mat& shot) { return cv::Rect(0, 0, 330, shot.rows - 40); }

TEST(StudioBuilderGl, SettingsPanelMatchesTheGolden) {
  StudioModel model;
  ASSERT_TRUE(model.setParam("planes.min_pixels", 1500));
  ASSERT_TRUE(model.setParam("lines.colour_edges", 1 - model.params().get("lines.colour_edges")));
  model.view().left = LeftPanel::Settings;
  StudioOptions o = facet::test::headlessOptions(4);
  RUN_HEADLESS_OR_SKIP(r, model, o);
  ASSERT_EQ(r.last_frame_bgr.size(), cv::Size(1280, 800));
  saveForInspection(r.last_frame_bgr, "studio-settings.png");
  expectMatchesGolden(r.last_frame_bgr(leftColumn(r.last_frame_bgr)).clone(), "studio_settings_panel.png");
}

TEST(StudioBuilderGl, BuilderPanelWithAHandMadeMapMatchesTheGolden) {
  const fs::path dir = fs::temp_directory_path() / "facet-studio-builder-golden";
  fs::remove_all(dir);
  fs::create_directories(dir);
  StudioModel model;
  ASSERT_TRUE(model.map().createMap(dir / "hand.facetmap", handMap())) << model.map().lastMessage();
  ASSERT_TRUE(model.map().selectModel(5));
  ASSERT_TRUE(model.map().setFeatureIgnored(5, maps::FeatureKind::kSurface, {1}, true));
  ASSERT_TRUE(model.map().setFeatureLabel(5, maps::FeatureKind::kLine, 0, "worktop edge"));
  model.view().left = LeftPanel::Builder;
  StudioOptions o = facet::test::headlessOptions(4);
  RUN_HEADLESS_OR_SKIP(r, model, o);
  fs::remove_all(dir);
  ASSERT_EQ(r.last_frame_bgr.size(), cv::Size(1280, 800));
  saveForInspection(r.last_frame_bgr, "studio-builder.png");
  expectMatchesGolden(r.last_frame_bgr(leftColumn(r.last_frame_bgr)).clone(), "studio_builder_panel.png");
}

// Real data: the builder during a map build (progress bar and Cancel) beside
// the frame with its feature overlay. Numbers follow the extractor, so it is
// checked loosely and saved for a look.
TEST(StudioBuilderGl, SevenScenesBuildInProgressBesideTheFeatureOverlay) {
  SKIP_WITHOUT_KITCHEN();
  TempDir tmp;
  StudioModel model;
  ASSERT_TRUE(model.openRecording(kitchenDir(), kitchenOptions())) << model.openError();
  model.setFrame(300);
  StudioBuilder builder;
  ASSERT_TRUE(builder.createEmptyMap(model, tmp / "kitchen.facetmap")) << builder.lastMessage();
  ModelAnnotations notes;
  notes.name = "Worktop";
  ASSERT_TRUE(builder.addCurrentFrame(model, notes)) << builder.lastMessage();
  model.jobs().wait();
  ASSERT_EQ(model.map().map()->models.size(), 1u) << model.jobs().lastMessage();
  ASSERT_TRUE(
      model.map().setFeatureIgnored(model.map().selectedId(), maps::FeatureKind::kSurface, {2}, true));
  model.view().left = LeftPanel::Builder;
  model.view().frame_features = true;
  MapBuildForm form;
  form.selection = "every";
  form.every_n = 1;
  form.first = 0, form.last = 199;
  form.out_path = tmp / "built.facetmap";
  ASSERT_TRUE(builder.buildMap(model, form)) << builder.lastMessage();
  StudioOptions o = facet::test::headlessOptions(30);
  RUN_HEADLESS_OR_SKIP(r, model, o);
  const bool still_running = model.jobs().busy();
  model.jobs().cancel();
  model.jobs().wait();
  ASSERT_EQ(r.last_frame_bgr.size(), cv::Size(1280, 800));
  saveForInspection(r.last_frame_bgr, "studio-builder-7scenes.png");
  EXPECT_TRUE(still_running) << "the window ran while the build went on";
  EXPECT_FALSE(fs::exists(form.out_path));
  cv::Scalar mean, stddev;
  cv::meanStdDev(r.last_frame_bgr(leftColumn(r.last_frame_bgr)), mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 30.0) << "the builder panel looks blank";
}

}  // namespace
}  // namespace facet::ui
