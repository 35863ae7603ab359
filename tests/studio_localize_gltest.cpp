// The localisation debugger: StudioLocalize without a window
// (StudioLocalize.*: a 7-Scenes frame that is in a small map is recognised
// as its own local model, selection clamps, the ground truth ranks it
// first, refusals leave the shown result; explainPose gives the right
// reason for a perturbed pose), and the Localise panel with a result
// rendered headless through EGL (StudioLocalizeGl.*). Part of studio_gltest;
// tests needing ../shared/data skip without it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/params.h"
#include "core/recognition/explain.h"
#include "core/recognition/map_builder.h"
#include "maps/map_database.h"
#include "render/gl_context.h"
#include "studio_test_support.h"
#include "test_support.h"
#include "ui/script_targets.h"
#include "ui/studio_app.h"
#include "ui/studio_model.h"

namespace facet::ui {
namespace {

namespace fs = std::filesystem;
using facet::test::TempDir;
using facet::test::expectMatchesGolden;
using facet::test::quoted;
using facet::test::runShell;

constexpr int kMapFrames[] = {0, 60, 120, 180, 240};
constexpr int kQueryFrame = 120;  // a map frame: its own local model must win

using facet::test::kitchenDir;
using facet::test::kitchenOptions;

// A map of five 7-Scenes frames, built once for all tests of this file.
const fs::path& kitchenMap() {
  static TempDir* tmp = new TempDir();  // lives to the end of the process
  static fs::path path;
  if (path.empty()) {
    const auto rec = facet::openRecording(kitchenDir(), kitchenOptions());
    auto processing = recognition::frameProcessorOptionsFromParams(ParamSet(), "HSV16S");
    processing.map_extras = true;
    recognition::MapBuildOptions build;
    build.selection = "list";
    build.frames.assign(std::begin(kMapFrames), std::end(kMapFrames));
    build.fuse_radius_m = 0;
    path = *tmp / "kitchen.facetmap";
    maps::MapDatabase::create(path, recognition::buildMap(*rec, processing, build));
  }
  return path;
}

#define NEED_KITCHEN() FACET_SKIP_WITHOUT_DATA(kitchenDir())

// The studio with the kitchen recording at the query frame and the map open.
void openKitchen(StudioModel& model) {
  ASSERT_TRUE(model.openRecording(kitchenDir(), kitchenOptions())) << model.openError();
  model.setFrame(kQueryFrame);
  ASSERT_TRUE(model.map().openMap(kitchenMap())) << model.map().lastMessage();
}

int indexOfName(const recognition::Map& map, const std::string& name) {
  for (size_t k = 0; k < map.models.size(); ++k)
    if (map.models[k].name == name) return int(k);
  return -1;
}

TEST(StudioLocalize, CurrentFrameIsRecognisedAsItsOwnLocalModel) {
  NEED_KITCHEN();
  StudioModel model;
  openKitchen(model);
  StudioLocalize& loc = model.localize();
  const uint64_t v0 = loc.version();
  ASSERT_TRUE(loc.localizeCurrentFrame(model)) << loc.lastMessage();
  EXPECT_TRUE(loc.running(model));
  model.jobs().wait();
  ASSERT_FALSE(loc.lastFailed()) << loc.lastMessage();
  ASSERT_TRUE(loc.hasResult());
  EXPECT_NE(loc.version(), v0);
  const auto& r = *loc.result();
  ASSERT_FALSE(r.ranked.empty());
  const auto& map = *loc.resultMap();
  const int own = indexOfName(map, "frame-000120");
  ASSERT_GE(own, 0);
  EXPECT_EQ(r.ranked[0].model, own) << r.decision;
  EXPECT_TRUE(r.known) << r.decision;
  EXPECT_LT(r.ranked[0].T_model_query.translation().norm(), 0.05);
  EXPECT_EQ(loc.selectedIndex(), 0);
  EXPECT_EQ(loc.selectedModelId(), map.models[size_t(own)].id);
  ASSERT_NE(loc.query(), nullptr);
  EXPECT_GT(loc.query()->surfaces.size(), 5u);
  // Drawing data: the label image and every query surface's segment in it.
  const LocalizeOutcome& o = *loc.outcome();
  ASSERT_FALSE(o.labels.empty());
  EXPECT_EQ(o.labels.size(), o.color_bgr.size());
  for (size_t i = 0; i < o.surface_segment.size(); ++i) EXPECT_GE(o.surface_segment[i], 0) << "query surface " << i;
  // Matched pairs appear in both pictures.
  const cv::Mat q = tintedQueryImage(o, loc.selectedHypothesis()), m = modelImage(map, own, loc.selectedHypothesis());
  ASSERT_FALSE(q.empty());
  ASSERT_FALSE(m.empty());
  const cv::Vec3b c0 = matchColorBgr(0);
  cv::Mat hsv;
  cv::cvtColor(q, hsv, cv::COLOR_BGR2HSV);
  std::vector<cv::Mat> ch;
  cv::split(hsv, ch);
  EXPECT_GT(cv::countNonZero(ch[1] > 80), int(q.total() / 20)) << "no tinted segments in the query picture";
  (void)c0;
  // The similarity matrix is query surfaces x model surfaces, values in [0, 1].
  const auto& sim = loc.selectedSimilarity();
  ASSERT_EQ(sim.size(), loc.query()->surfaces.size() * map.models[size_t(own)].surfaces.size());
  for (float h : sim) EXPECT_TRUE(h == -1.f || (h >= 0 && h <= 1.0001f)) << h;
}

TEST(StudioLocalize, SelectionStepsAndClamps) {
  NEED_KITCHEN();
  StudioModel model;
  openKitchen(model);
  StudioLocalize& loc = model.localize();
  loc.previous();  // nothing shown: a no-op
  EXPECT_EQ(loc.selectedHypothesis(), nullptr);
  ASSERT_TRUE(loc.localizeCurrentFrame(model)) << loc.lastMessage();
  model.jobs().wait();
  const int n = int(loc.hypothesisCount());
  ASSERT_GE(n, 2) << "needs at least two hypotheses to step through";
  uint64_t v = loc.version();
  loc.previous();
  EXPECT_EQ(loc.selectedIndex(), 0);
  EXPECT_EQ(loc.version(), v) << "a clamped step changes nothing";
  loc.next();
  EXPECT_EQ(loc.selectedIndex(), 1);
  EXPECT_NE(loc.version(), v);
  EXPECT_EQ(loc.selectedHypothesis(), &loc.result()->ranked[1]);
  for (int k = 0; k < n + 3; ++k) loc.next();
  EXPECT_EQ(loc.selectedIndex(), n - 1);
  loc.select(-5);
  EXPECT_EQ(loc.selectedIndex(), 0);
  loc.select(1000);
  EXPECT_EQ(loc.selectedIndex(), n - 1);
}

TEST(StudioLocalize, GroundTruthRanksTheRightModelFirstAndExplainsIt) {
  NEED_KITCHEN();
  StudioModel model;
  openKitchen(model);
  StudioLocalize& loc = model.localize();
  ASSERT_TRUE(loc.localizeCurrentFrame(model));
  model.jobs().wait();
  const LocalizeOutcome& o = *loc.outcome();
  ASSERT_TRUE(o.T_map_query_gt.has_value());
  ASSERT_TRUE(o.truth.has_value());
  const auto& g = *o.truth;
  const int own = indexOfName(*o.map, "frame-000120");
  EXPECT_EQ(g.expected_model, own);
  EXPECT_EQ(g.expected_rank, 1);
  EXPECT_EQ(g.fchi, 1);
  ASSERT_EQ(g.correct.size(), o.result.ranked.size());
  EXPECT_TRUE(g.correct[0]);
  EXPECT_LT(g.top_error_m, 0.05);
  // The explanation of the right model at the true pose: most of its
  // surfaces match, and every surface has a verdict with words.
  ASSERT_TRUE(o.expected.has_value());
  const auto& ex = *o.expected;
  EXPECT_EQ(ex.surfaces.size(), o.map->models[size_t(own)].surfaces.size());
  EXPECT_GT(ex.matchedSurfaces(), int(ex.surfaces.size()) / 2);
  EXPECT_GT(ex.scored.score, 30);
  for (const auto& v : ex.surfaces) EXPECT_FALSE(v.why.empty());
}

TEST(StudioLocalize, NearbyFrameNamesTheModelThatShouldWin) {
  NEED_KITCHEN();
  StudioModel model;
  openKitchen(model);
  model.setFrame(kQueryFrame + 15);  // half a second later: not a map frame
  StudioLocalize& loc = model.localize();
  ASSERT_TRUE(loc.localizeCurrentFrame(model));
  model.jobs().wait();
  const LocalizeOutcome& o = *loc.outcome();
  ASSERT_TRUE(o.truth.has_value());
  const int own = indexOfName(*o.map, "frame-000120");
  EXPECT_EQ(o.truth->expected_model, own);
  EXPECT_GT(o.truth->expected_distance_m, 0.0);
  EXPECT_GE(o.truth->fchi, 1) << o.result.decision;
  ASSERT_TRUE(o.expected.has_value());
  // Another viewpoint: some of the model's surfaces are not matched, and
  // each of those says which test stopped it.
  int failed = 0;
  for (const auto& v : o.expected->surfaces)
    if (v.fate != recognition::FeatureFate::kMatched) {
      ++failed;
      EXPECT_FALSE(v.why.empty());
    }
  EXPECT_GT(failed, 0);
  EXPECT_GT(o.expected->matchedSurfaces(), 3);
}

TEST(StudioLocalize, QueryAwayFromEveryMappedPlaceHasNoExpectedModel) {
  NEED_KITCHEN();
  StudioModel model;
  openKitchen(model);
  // The first frame whose camera is more than a metre from every map frame's.
  const Recording& rec = *model.recording();
  long far = -1;
  for (size_t f = 0; f < rec.size() && far < 0; f += 10) {
    if (!rec.info(f).T_world_camera) continue;
    bool away = true;
    for (int m : kMapFrames)
      away = away && (rec.info(size_t(m)).T_world_camera->translation() - rec.info(f).T_world_camera->translation()).norm() > 1.0;
    if (away) far = long(f);
  }
  if (far < 0) GTEST_SKIP() << "no frame of the recording is a metre away from the map frames";
  model.setFrame(far);
  StudioLocalize& loc = model.localize();
  ASSERT_TRUE(loc.localizeCurrentFrame(model));
  model.jobs().wait();
  ASSERT_TRUE(loc.hasResult()) << loc.lastMessage();
  const LocalizeOutcome& o = *loc.outcome();
  ASSERT_TRUE(o.truth.has_value());
  EXPECT_EQ(o.truth->expected_model, -1) << "frame " << far;
  EXPECT_EQ(o.truth->fchi, 0) << "no hypothesis can be correct at an unmapped place";
  EXPECT_FALSE(o.expected.has_value());
}

TEST(StudioLocalize, ParameterChangeAsksForARerun) {
  NEED_KITCHEN();
  StudioModel model;
  openKitchen(model);
  StudioLocalize& loc = model.localize();
  EXPECT_FALSE(loc.needsRerun(model));
  ASSERT_TRUE(loc.localizeCurrentFrame(model));
  model.jobs().wait();
  EXPECT_FALSE(loc.needsRerun(model));
  ASSERT_TRUE(model.setParam("recognition.min_score", 1e4));
  ASSERT_TRUE(loc.needsRerun(model));
  ASSERT_TRUE(loc.rerun(model)) << loc.lastMessage();
  EXPECT_FALSE(loc.needsRerun(model)) << "asked once per change";
  model.jobs().wait();
  EXPECT_FALSE(loc.result()->known) << "min_score 1e4 must make every place unknown: " << loc.result()->decision;
}

TEST(StudioLocalize, RefusalsSayWhyAndKeepTheResult) {
  NEED_KITCHEN();
  StudioModel model;
  StudioLocalize& loc = model.localize();
  EXPECT_FALSE(loc.localizeCurrentFrame(model));
  EXPECT_TRUE(loc.lastFailed());
  EXPECT_NE(loc.lastMessage().find("map"), std::string::npos) << loc.lastMessage();
  openKitchen(model);
  ASSERT_TRUE(loc.localizeCurrentFrame(model));
  model.jobs().wait();
  ASSERT_TRUE(loc.hasResult());
  const auto* shown = loc.outcome();
  // A file that does not exist: the job fails, the result stays.
  ASSERT_TRUE(loc.localizeFile(model, "/nonexistent/recording"));
  model.jobs().wait();
  EXPECT_TRUE(loc.lastFailed());
  EXPECT_FALSE(loc.lastMessage().empty());
  EXPECT_EQ(loc.outcome(), shown);
  EXPECT_FALSE(loc.localizeFile(model, ""));
  EXPECT_EQ(loc.outcome(), shown);
  // A parameter change reruns the shown result's query, not the failed one.
  ASSERT_TRUE(model.setParam("recognition.min_score", 31));
  ASSERT_TRUE(loc.needsRerun(model));
  ASSERT_TRUE(loc.rerun(model));
  model.jobs().wait();
  EXPECT_FALSE(loc.lastFailed()) << loc.lastMessage();
  EXPECT_NE(loc.outcome(), shown);
  EXPECT_EQ(loc.outcome()->query.name, "frame-000120");
  EXPECT_FALSE(loc.needsRerun(model));
}

TEST(StudioLocalize, CancelKeepsTheShownResultAndSaysSo) {
  NEED_KITCHEN();
  StudioModel model;
  openKitchen(model);
  StudioLocalize& loc = model.localize();
  ASSERT_TRUE(loc.localizeCurrentFrame(model));
  model.jobs().wait();
  const auto* shown = loc.outcome();
  ASSERT_TRUE(loc.localizeCurrentFrame(model));
  model.jobs().cancel();  // before the worker's first check
  model.jobs().wait();
  loc.update(model);
  if (loc.outcome() != shown) GTEST_SKIP() << "the job finished before the cancel reached it";
  EXPECT_TRUE(loc.lastFailed());
  EXPECT_NE(loc.lastMessage().find("cancelled"), std::string::npos) << loc.lastMessage();
}

TEST(StudioLocalize, QueryFromAnotherCameraOrWithoutDepthIsRefused) {
  NEED_KITCHEN();
  TempDir tmp;
  // Another camera: a depth image of another size beside its colour image.
  cv::Mat depth(240, 320, CV_16UC1, cv::Scalar(1500)), color(240, 320, CV_8UC3, cv::Scalar(90, 120, 150));
  ASSERT_TRUE(cv::imwrite((tmp / "small.depth.png").string(), depth));
  ASSERT_TRUE(cv::imwrite((tmp / "small.color.png").string(), color));
  // No valid depth: the map's camera size, every reading zero.
  cv::Mat empty(480, 640, CV_16UC1, cv::Scalar(0)), color2(480, 640, CV_8UC3, cv::Scalar(90, 120, 150));
  ASSERT_TRUE(cv::imwrite((tmp / "hole.depth.png").string(), empty));
  ASSERT_TRUE(cv::imwrite((tmp / "hole.color.png").string(), color2));
  StudioModel model;
  ASSERT_TRUE(model.map().openMap(kitchenMap())) << model.map().lastMessage();
  StudioLocalize& loc = model.localize();
  ASSERT_TRUE(loc.localizeFile(model, tmp / "small.depth.png"));
  model.jobs().wait();
  EXPECT_TRUE(loc.lastFailed());
  EXPECT_NE(loc.lastMessage().find("camera"), std::string::npos) << loc.lastMessage();
  EXPECT_FALSE(loc.hasResult());
  RecordingOptions ro = kitchenOptions();
  ASSERT_TRUE(loc.localizeFile(model, tmp / "hole.depth.png", ro));
  model.jobs().wait();
  EXPECT_TRUE(loc.lastFailed());
  EXPECT_NE(loc.lastMessage().find("depth"), std::string::npos) << loc.lastMessage();
  EXPECT_FALSE(loc.hasResult());
  // The current frame of the right camera still works after both.
  ASSERT_TRUE(model.openRecording(kitchenDir(), kitchenOptions())) << model.openError();
  ASSERT_TRUE(loc.localizeCurrentFrame(model)) << loc.lastMessage();
  model.jobs().wait();
  EXPECT_TRUE(loc.hasResult()) << loc.lastMessage();
}

TEST(StudioLocalize, ExplainAgreesWithTheRecogniserAtItsOwnPoses) {
  NEED_KITCHEN();
  StudioModel model;
  openKitchen(model);
  model.setFrame(kQueryFrame + 15);
  StudioLocalize& loc = model.localize();
  ASSERT_TRUE(loc.localizeCurrentFrame(model));
  model.jobs().wait();
  const LocalizeOutcome& o = *loc.outcome();
  const auto ro = recognition::recognizerOptionsFromParams(model.params());
  for (size_t k = 0; k < std::min<size_t>(3, o.result.ranked.size()); ++k) {
    const auto& h = o.result.ranked[k];
    const auto ex = recognition::explainPose(*o.map, h.model, o.query, h.T_model_query, ro);
    EXPECT_NEAR(ex.scored.score, h.score, 1e-6 * std::max(1.0, std::abs(h.score))) << "rank " << k + 1;
    EXPECT_EQ(ex.matchedSurfaces(), int(h.surfaces.size())) << "rank " << k + 1;
    EXPECT_EQ(ex.matchedLines(), int(h.lines.size())) << "rank " << k + 1;
    for (const auto& m : h.surfaces) {
      ASSERT_LT(size_t(m.model), ex.surfaces.size());
      EXPECT_EQ(ex.surfaces[size_t(m.model)].fate, recognition::FeatureFate::kMatched);
      EXPECT_EQ(ex.surfaces[size_t(m.model)].query, m.query);
    }
  }
}

TEST(StudioLocalize, ExplainNamesTheGateAPerturbedPoseFails) {
  NEED_KITCHEN();
  StudioModel model;
  openKitchen(model);
  StudioLocalize& loc = model.localize();
  ASSERT_TRUE(loc.localizeCurrentFrame(model));
  model.jobs().wait();
  const LocalizeOutcome& o = *loc.outcome();
  const int own = indexOfName(*o.map, "frame-000120");
  const auto& M = o.map->models[size_t(own)];
  const auto ro = recognition::recognizerOptionsFromParams(model.params());
  const Eigen::Isometry3d T_true = M.T_map_model.inverse() * *o.T_map_query_gt;
  const auto at_truth = recognition::explainPose(*o.map, own, o.query, T_true, ro);
  ASSERT_EQ(at_truth.surfaces[0].fate, recognition::FeatureFate::kMatched) << at_truth.surfaces[0].why;
  // Moved 0.4 m along the first surface's normal: its plane no longer fits
  // at the offset, though the normals still agree.
  Eigen::Isometry3d T_shift = T_true;
  T_shift.pretranslate(0.4 * M.surfaces[0].n);
  const auto shifted = recognition::explainPose(*o.map, own, o.query, T_shift, ro);
  EXPECT_EQ(shifted.surfaces[0].fate, recognition::FeatureFate::kOffset) << shifted.surfaces[0].why;
  EXPECT_LT(shifted.matchedSurfaces(), at_truth.matchedSurfaces());
  EXPECT_LT(shifted.scored.score, at_truth.scored.score);
  // Turned 40 deg about the optical axis: no normal within the 15 deg gate
  // for a surface whose normal is far from that axis.
  Eigen::Isometry3d T_turn = T_true;
  T_turn.linear() = T_true.linear() * Eigen::AngleAxisd(40 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto turned = recognition::explainPose(*o.map, own, o.query, T_turn, ro);
  int direction_fails = 0;
  for (const auto& v : turned.surfaces) direction_fails += v.fate == recognition::FeatureFate::kDirection;
  EXPECT_GT(direction_fails, 0);
  EXPECT_LT(turned.matchedSurfaces(), at_truth.matchedSurfaces());
  // Turned 180 deg about y: the model now lies behind the query camera.
  Eigen::Isometry3d T_back = T_true;
  T_back.linear() = T_true.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const auto back = recognition::explainPose(*o.map, own, o.query, T_back, ro);
  int out_of_view = 0;
  for (const auto& v : back.surfaces) out_of_view += v.fate == recognition::FeatureFate::kNotInView;
  EXPECT_GT(out_of_view, int(back.surfaces.size()) / 2);
}

// The recordings of one `facet synth bench` folder share its world frame, so
// a query of the "unchanged" subset is checked against a map of the "map"
// recording: the ground-truth tab works there too, not only for queries
// taken from the map's own recording.
TEST(StudioLocalize, SyntheticBenchQueriesAreCheckedAgainstTheMapsGroundTruth) {
  TempDir tmp;
  const fs::path bin = fs::path(FACET_STUDIO_EXE).parent_path() / "facet";
  const fs::path bench = tmp / "bench", map_path = tmp / "bench.facetmap";
  ASSERT_EQ(runShell(quoted(bin) + " synth bench --out " + quoted(bench) + " --size small --seed 1 >/dev/null 2>&1"), 0);
  ASSERT_EQ(runShell(quoted(bin) + " map build " + quoted(bench / "map") + " --out " + quoted(map_path) +
                     " >/dev/null 2>&1"),
            0);
  StudioModel model;
  ASSERT_TRUE(model.map().openMap(map_path)) << model.map().lastMessage();
  ASSERT_TRUE(model.openRecording(bench / "queries" / "unchanged")) << model.openError();
  StudioLocalize& loc = model.localize();
  ASSERT_TRUE(loc.localizeCurrentFrame(model)) << loc.lastMessage();
  model.jobs().wait();
  ASSERT_TRUE(loc.hasResult()) << model.jobs().lastMessage();
  ASSERT_TRUE(loc.outcome()->truth.has_value()) << "a query of the same synthetic benchmark has usable ground truth";
  EXPECT_EQ(loc.outcome()->truth->fchi, 1) << "the demo building's unchanged queries are recognised first time";
  EXPECT_GE(loc.outcome()->truth->expected_model, 0);

  // A recording outside the benchmark folder (same camera, own world) is not compared.
  fs::copy(bench / "queries" / "unchanged", tmp / "elsewhere", fs::copy_options::recursive);
  ASSERT_TRUE(model.openRecording(tmp / "elsewhere")) << model.openError();
  ASSERT_TRUE(loc.localizeCurrentFrame(model)) << loc.lastMessage();
  model.jobs().wait();
  ASSERT_TRUE(loc.hasResult());
  EXPECT_FALSE(loc.outcome()->truth.has_value()) << "another recording's world frame is not the map's";
}

// [SECTION] the panel through EGL

TEST(StudioLocalizeGl, PanelShowsTheResult) {
  NEED_KITCHEN();
  StudioModel model;
  openKitchen(model);
  model.view().right = RightPanel::Localise;
  StudioLocalize& loc = model.localize();
  ASSERT_TRUE(loc.localizeCurrentFrame(model));
  model.jobs().wait();
  ASSERT_TRUE(loc.hasResult());
  loc.next();  // a selection other than the first: the highlighted row moves
  StudioOptions o = facet::test::headlessOptions(4);
  RUN_HEADLESS_OR_SKIP(r, model, o);
  // The 3-D view follows the selected hypothesis (studio_app.cpp followHypothesis).
  EXPECT_EQ(model.view().scene.mode, SceneMode::Hypothesis);
  EXPECT_TRUE(model.view().scene.hypothesis.valid());
  EXPECT_EQ(model.view().scene.hypothesis.h, loc.selectedHypothesis());
  EXPECT_EQ(model.view().scene.hypothesis.query, loc.query());
  const cv::Mat& shot = r.last_frame_bgr;
  ASSERT_EQ(shot.size(), cv::Size(1280, 800));
facet::test::saveForInspection(shot, "studio-localise.png");
  EXPECT_FALSE(loc.needsRerun(model)) << "drawing must not start a rerun by itself";
  // The Localise tile (right of the left column, above the 3-D view) has text and bars on it.
  const cv::Rect tile(420, 60, 840, 300);
  cv::Scalar mean, stddev;
  cv::meanStdDev(shot(tile), mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 30.0) << "the localise panel looks blank";
  // The posterior bars are amber: some pixels of that colour in the tile.
  cv::Mat amber;
  cv::inRange(shot(tile), cv::Scalar(0, 130, 190), cv::Scalar(80, 190, 240), amber);
  EXPECT_GT(cv::countNonZero(amber), 100) << "no posterior bars";
  // No golden here: the numbers follow the feature extractor and the
  // recogniser (as studio_map_gltest.cpp's 7-Scenes test); the empty panel
  // has one (EmptyPanelOffersTheQuerySources).
}

TEST(StudioLocalizeGl, EveryDetailTabDraws) {
  NEED_KITCHEN();
  StudioModel model;
  openKitchen(model);
  model.view().right = RightPanel::Localise;
  StudioLocalize& loc = model.localize();
  ASSERT_TRUE(loc.localizeCurrentFrame(model));
  model.jobs().wait();
  const char* names[] = {"terms", "images", "similarity", "truth"};
  for (int k = 0; k < 4; ++k) {
    loc.showTab(LocaliseTab(k));
    StudioOptions o = facet::test::headlessOptions(4);
    RUN_HEADLESS_OR_SKIP(r, model, o);
    EXPECT_EQ(int(loc.tab()), k) << "the panel keeps the tab a script chose";
    const cv::Mat& shot = r.last_frame_bgr;
facet::test::saveForInspection(shot, (std::string("studio-localise-") + names[k] + ".png"));
    // The detail area (right part of the tile) is not blank.
    const cv::Rect detail(760, 90, 500, 300);
    cv::Scalar mean, stddev;
    cv::meanStdDev(shot(detail), mean, stddev);
    EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 20.0) << names[k] << " tab looks blank";
    ASSERT_NE(findScriptTarget("Localise/Images"), nullptr) << "the Images tab is not a script target";
    if (LocaliseTab(k) == LocaliseTab::Images) {
      // Both pictures carry the first pair's colour.
      const cv::Vec3b c = matchColorBgr(0);
      cv::Mat hit;
      cv::inRange(shot(detail), cv::Scalar(c[0] * 0.5, c[1] * 0.5, c[2] * 0.5) - cv::Scalar(10, 10, 10),
                  cv::Scalar(c[0], c[1], c[2]) + cv::Scalar(25, 25, 25), hit);
      const int half = detail.width / 2;
      EXPECT_GT(cv::countNonZero(hit.colRange(0, half)), 50) << "query picture has no first-pair colour";
      EXPECT_GT(cv::countNonZero(hit.colRange(half, detail.width)), 50) << "model picture has no first-pair colour";
    }
  }
}

// Before any localisation: the buttons are there (scripts click them by
// name) and the panel says what to do; saved as studio-localise-empty.png.
TEST(StudioLocalizeGl, EmptyPanelOffersTheQuerySources) {
  StudioModel model;
  model.view().right = RightPanel::Localise;
  StudioOptions o = facet::test::headlessOptions(3);
  RUN_HEADLESS_OR_SKIP(r, model, o);
#ifdef FACET_GLTEST_OUT
  fs::create_directories(FACET_GLTEST_OUT);
  cv::imwrite((fs::path(FACET_GLTEST_OUT) / "studio-localise-empty.png").string(), r.last_frame_bgr);
#endif
  EXPECT_NE(findScriptTarget("Localise/Localise this frame"), nullptr);
  EXPECT_NE(findScriptTarget("Localise/Localise file"), nullptr);
  EXPECT_EQ(findScriptTarget("Localise/Next >"), nullptr) << "no result: no stepping";
  // The Localise tile above the 3-D view (no frame times in it).
  expectMatchesGolden(r.last_frame_bgr(cv::Rect(336, 36, 940, 390)).clone(), "studio_localise_empty.png");
}

// Saved for a look (studio-localise-nearby-truth.png): the ground-truth tab
// of a query that is not a map frame lists failed features with reasons.
TEST(StudioLocalizeGl, GroundTruthTabOfANearbyFrame) {
  NEED_KITCHEN();
  StudioModel model;
  openKitchen(model);
  model.setFrame(kQueryFrame + 15);
  model.view().right = RightPanel::Localise;
  StudioLocalize& loc = model.localize();
  ASSERT_TRUE(loc.localizeCurrentFrame(model));
  model.jobs().wait();
  loc.showTab(LocaliseTab::GroundTruth);
  StudioOptions o = facet::test::headlessOptions(4);
  RUN_HEADLESS_OR_SKIP(r, model, o);
#ifdef FACET_GLTEST_OUT
  fs::create_directories(FACET_GLTEST_OUT);
  cv::imwrite((fs::path(FACET_GLTEST_OUT) / "studio-localise-nearby-truth.png").string(), r.last_frame_bgr);
#endif
  // The orange verdicts of failed features are drawn.
  cv::Mat orange;
  cv::inRange(r.last_frame_bgr(cv::Rect(760, 90, 500, 330)), cv::Scalar(60, 120, 200), cv::Scalar(120, 190, 255),
              orange);
  EXPECT_GT(cv::countNonZero(orange), 30) << "no failed-feature verdicts drawn";
}

}  // namespace
}  // namespace facet::ui
