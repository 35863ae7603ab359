// The studio's 3-D map view: the map and hypothesis scenes and the CPU
// picking of ui/map_scene.h without GL (MapScene.*: vertex counts, colours,
// poses, ignored features, picks, correspondence lines), the renderer's
// triangles and the viewport panel in Map mode through EGL (MapSceneGl.*:
// blending and GL state, a golden of a hand-made map with a picked
// surface, the 7-Scenes map). Part of studio_gltest.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/features/overlay.h"
#include "core/params.h"
#include "core/recognition/map_builder.h"
#include "map_samples.h"
#include "maps/map_database.h"
#include "render/gl.h"
#include "render/gl_context.h"
#include "render/offscreen_target.h"
#include "render/scene_renderer.h"
#include "studio_test_support.h"
#include "test_support.h"
#include "ui/map_scene.h"
#include "ui/studio_app.h"
#include "ui/studio_model.h"
#include "ui/studio_script.h"

namespace facet::ui {
namespace {

namespace fs = std::filesystem;
using recognition::Hypothesis;
using recognition::LocalModel;
using recognition::Map;
using recognition::ModelLine;
using recognition::ModelSurface;
using render::ColoredVertex;
using render::SceneGeometry;

// [SECTION] a hand-made map: per local model a 2 m square wall 3 m ahead
// (with a triangulated outline), a floor without an outline (drawn as its
// extent) and one line along the wall's bottom edge.

ModelSurface withSquareOutline(ModelSurface s) {
  const Eigen::Vector3f c = s.centroid_m.cast<float>();
  const Eigen::Vector3f x = s.R_model_surface.col(0).cast<float>(), y = s.R_model_surface.col(1).cast<float>();
  s.outline_m = {c - x - y, c + x - y, c + x + y, c - x + y};
  s.outline_triangles = {0, 1, 2, 0, 2, 3};
  s.mean_rgb = Eigen::Vector3f(0.8f, 0.2f, 0.1f);
  return s;
}

LocalModel handModel(int id, const Eigen::Vector3d& t_map_model) {
  LocalModel m;
  m.id = id;
  m.name = "model-" + std::to_string(id);
  m.T_map_model.translation() = t_map_model;
  m.surfaces.push_back(withSquareOutline(test::planeSurface(Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0, 3))));
  m.surfaces.push_back(test::planeSurface(Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 1.2, 2)));
  ModelLine l;
  l.p0_m = Eigen::Vector3d(-1, 1, 3), l.p1_m = Eigen::Vector3d(1, 1, 3);
  l.direction = Eigen::Vector3d::UnitX(), l.length_m = 2;
  l.type = int(features::LineType::kIntersection);
  m.lines.push_back(l);
  return m;
}

Map handMap() {
  Map map;
  map.camera = {640, 480, 525, 525, 319.5, 239.5};
  map.descriptor = "HSV16S";
  map.models.push_back(handModel(4, Eigen::Vector3d(0, 0, 0)));
  map.models.push_back(handModel(9, Eigen::Vector3d(5, 0, 0)));
  return map;
}

MapSceneOptions bare() {
  MapSceneOptions o;
  o.frusta = false;
  o.edges = false;
  return o;
}

Eigen::Vector3f pos(const ColoredVertex& v) { return {v.x, v.y, v.z}; }

// [SECTION] scenes, no GL

TEST(MapScene, CountsVerticesPerSurfaceLineAndFrustum) {
  const Map map = handMap();
  SceneGeometry g;
  buildMapScene(map, bare(), &g);
  // Per model: the wall's 2 outline triangles + the floor's extent rectangle (2).
  EXPECT_EQ(g.triangles.size(), 2u * (6 + 6));
  EXPECT_EQ(g.lines.size(), 2u * 2);
  EXPECT_TRUE(g.points.empty());
  MapSceneOptions o = bare();
  o.frusta = true;
  buildMapScene(map, o, &g);
  EXPECT_EQ(g.lines.size(), 2u * (2 + 16)) << "a frustum is 8 segments";
  o.surfaces = o.lines = false;
  buildMapScene(map, o, &g);
  EXPECT_TRUE(g.triangles.empty());
  EXPECT_EQ(g.lines.size(), 2u * 16);
}

TEST(MapScene, DecimationMergesCloseOutlineVerticesOnly) {
  Map map = handMap();
  map.models.resize(1);
  // A fan over a pixel-stepped edge: 200 vertices 5 mm apart along x.
  ModelSurface& wall = map.models[0].surfaces[0];
  wall.outline_m = {Eigen::Vector3f(0, -1, 3)};
  for (int i = 0; i < 200; ++i) wall.outline_m.push_back(Eigen::Vector3f(-0.5f + 0.005f * i, 0.5f, 3));
  wall.outline_triangles.clear();
  for (uint32_t i = 1; i + 1 < 201; ++i) wall.outline_triangles.insert(wall.outline_triangles.end(), {0u, i, i + 1});
  MapSceneOptions o = bare();
  o.lines = false;
  o.decimate_m = 0;
  SceneGeometry full, coarse;
  buildMapScene(map, o, &full);
  o.decimate_m = 0.04f;
  buildMapScene(map, o, &coarse);
  EXPECT_EQ(full.triangles.size(), 3u * (199 + 2));
  // 1 m of edge in 4 cm cells: ~25 triangles left of 199, plus the floor's 2.
  EXPECT_LT(coarse.triangles.size(), 3u * 40);
  EXPECT_GT(coarse.triangles.size(), 3u * 20);
  // The floor's 2 m rectangle keeps its two triangles either way.
  EXPECT_EQ(std::count_if(coarse.triangles.begin(), coarse.triangles.end(),
                          [](const ColoredVertex& v) { return std::abs(v.y - 1.2f) < 1e-6f; }),
            6);
}

TEST(MapScene, PosesMoveEveryVertexIntoTheMapFrame) {
  Map map = handMap();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(1.5, -0.5, 2);
  map.models[0].T_map_model = T;
  SceneGeometry g;
  buildMapScene(map, bare(), &g);
  const ModelSurface& wall = map.models[0].surfaces[0];
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3f expected =
        (T * wall.outline_m[wall.outline_triangles[size_t(k)]].cast<double>()).cast<float>();
    EXPECT_LT((pos(g.triangles[size_t(k)]) - expected).norm(), 1e-5f) << "vertex " << k;
  }
  // The line comes after all surfaces of the model.
  const Eigen::Vector3f p0 = (T * map.models[0].lines[0].p0_m).cast<float>();
  EXPECT_LT((pos(g.lines[0]) - p0).norm(), 1e-5f);
  // The second model (translated by 5 m in x) keeps its own pose.
  const Eigen::Vector3f q = pos(g.triangles[12]);
  EXPECT_NEAR(q.x(), 5 + wall.outline_m[0].x(), 1e-5f);
}

TEST(MapScene, ColoursFollowTheChosenScheme) {
  const Map map = handMap();
  SceneGeometry g;
  MapSceneOptions o = bare();
  o.color_by = ColorBy::Normal;
  buildMapScene(map, o, &g);
  // The wall's normal is (0, 0, -1): RGB (127.5, 127.5, 0); the floor's (0, -1, 0).
  EXPECT_NEAR(g.triangles[0].r, 128, 1);
  EXPECT_NEAR(g.triangles[0].g, 128, 1);
  EXPECT_EQ(g.triangles[0].b, 0);
  EXPECT_EQ(g.triangles[6].g, 0);
  EXPECT_NEAR(g.triangles[6].b, 128, 1);

  o.color_by = ColorBy::Segment;
  buildMapScene(map, o, &g);
  // segmentColor(0) (BGR), shaded by a fixed light: the channels keep their ratios.
  const cv::Vec3b bgr = features::segmentColor(0);
  const float k = float(g.triangles[0].r) / float(bgr[2]);
  EXPECT_GT(k, 0.55f);
  EXPECT_LE(k, 1.01f);
  EXPECT_NEAR(g.triangles[0].g, k * bgr[1], 2.5);
  EXPECT_NEAR(g.triangles[0].b, k * bgr[0], 2.5);
  EXPECT_NE(std::make_tuple(g.triangles[0].r, g.triangles[0].g, g.triangles[0].b),
            std::make_tuple(g.triangles[6].r, g.triangles[6].g, g.triangles[6].b))
      << "two segments, one colour";

  o.color_by = ColorBy::Descriptor;
  buildMapScene(map, o, &g);
  // The wall's mean colour is (0.8, 0.2, 0.1): red dominates after shading.
  EXPECT_GT(g.triangles[0].r, 2 * g.triangles[0].g);
  EXPECT_GT(g.triangles[0].g, g.triangles[0].b);
  // Lines by type (features::lineColor, BGR).
  const cv::Scalar line_bgr = features::lineColor(features::LineType::kIntersection);
  EXPECT_EQ(g.lines[0].r, uint8_t(line_bgr[2]));
  EXPECT_EQ(g.lines[0].g, uint8_t(line_bgr[1]));
}

TEST(MapScene, IgnoredFeaturesAreGreyAndTranslucentTheRestOpaque) {
  Map map = handMap();
  map.models[0].surfaces[1].ignored = true;
  map.models[0].lines[0].ignored = true;
  SceneGeometry g;
  buildMapScene(map, bare(), &g);
  for (size_t i = 0; i < g.triangles.size(); ++i) {
    const bool ignored = i >= 6 && i < 12;  // model 0's floor
    EXPECT_EQ(g.triangles[i].a, ignored ? kIgnoredAlpha : 255) << "vertex " << i;
  }
  auto grey = [](const ColoredVertex& v) { return std::abs(int(v.r) - v.b) < 16 && std::abs(int(v.g) - v.b) < 16; };
  EXPECT_TRUE(grey(g.triangles[6]));
  EXPECT_TRUE(grey(g.lines[0]));
  EXPECT_NE(g.lines[2].r, g.lines[2].g) << "model 9's line keeps its type colour";
}

TEST(MapScene, SelectedModelIsOutlinedAndItsFrustumHighlighted) {
  const Map map = handMap();
  SceneGeometry plain, selected;
  MapSceneOptions o;
  o.edges = false;
  buildMapScene(map, o, &plain);
  o.selected_model_id = 9;
  buildMapScene(map, o, &selected);
  // Model 9's two surfaces get their 4 boundary edges each.
  EXPECT_EQ(selected.lines.size(), plain.lines.size() + 2 * 2 * 4);
  // The unselected model is dimmed.
  EXPECT_LT(int(selected.triangles[0].r) + selected.triangles[0].g + selected.triangles[0].b,
            int(plain.triangles[0].r) + plain.triangles[0].g + plain.triangles[0].b);
}

TEST(MapScene, PickHitsTheSurfaceOrLineUnderTheRayAndMissesEmptySpace) {
  const Map map = handMap();
  SceneGeometry g;
  ScenePickIndex index;
  buildMapScene(map, bare(), &g, &index);
  const float tol = 0.01f;  // ~6 px of a 470 px high view
  // Straight ahead of model 9's camera, through its wall.
  PickHit hit = pickFeature(index, Eigen::Vector3f(5.2f, 0.1f, 0), Eigen::Vector3f(0, 0, 1), tol);
  ASSERT_TRUE(hit.hit());
  EXPECT_EQ(hit.feature.kind, FeatureRef::Kind::Surface);
  EXPECT_EQ(hit.feature.model_id, 9);
  EXPECT_EQ(hit.feature.index, 0);
  EXPECT_NEAR(hit.distance_m, 3.f, 1e-4f);
  // From below, up through model 4's floor (y = 1.2, extent rectangle).
  hit = pickFeature(index, Eigen::Vector3f(0.3f, 5, 2.2f), Eigen::Vector3f(0, -1, 0), tol);
  ASSERT_TRUE(hit.hit());
  EXPECT_EQ(hit.feature.model_id, 4);
  EXPECT_EQ(hit.feature.index, 1);
  EXPECT_NEAR(hit.distance_m, 3.8f, 1e-4f);
  // Just above the line on the wall's bottom edge: the line wins over the wall.
  hit = pickFeature(index, Eigen::Vector3f(0.2f, 0.99f, 0), Eigen::Vector3f(0, 0, 1), tol);
  ASSERT_TRUE(hit.hit());
  EXPECT_EQ(hit.feature.kind, FeatureRef::Kind::Line);
  EXPECT_EQ(hit.feature.model_id, 4);
  // Between the two models, and behind the cameras: nothing.
  EXPECT_FALSE(pickFeature(index, Eigen::Vector3f(2.5f, 0, 0), Eigen::Vector3f(0, 0, 1), tol).hit());
  EXPECT_FALSE(pickFeature(index, Eigen::Vector3f(0.2f, 0.1f, 0), Eigen::Vector3f(0, 0, -1), tol).hit());
  EXPECT_FALSE(pickFeature(index, Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0, 0, 0), tol).hit());
}

TEST(MapScene, PickTakesTheNearestOfTwoSurfaces) {
  Map map = handMap();
  map.models.resize(1);
  // A second wall in front of the first (1.5 m instead of 3 m).
  map.models[0].surfaces.push_back(
      withSquareOutline(test::planeSurface(Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0, 1.5))));
  SceneGeometry g;
  ScenePickIndex index;
  buildMapScene(map, bare(), &g, &index);
  const PickHit hit = pickFeature(index, Eigen::Vector3f(0.1f, 0.1f, 0), Eigen::Vector3f(0, 0, 2), 0.01f);
  ASSERT_TRUE(hit.hit());
  EXPECT_EQ(hit.feature.index, 2);
  EXPECT_NEAR(hit.distance_m, 1.5f, 1e-4f);
}

TEST(MapScene, PickedFeatureIsDrawnInTheAccentColour) {
  const Map map = handMap();
  SceneGeometry g;
  MapSceneOptions o = bare();
  o.picked = {FeatureRef::Kind::Surface, 9, 1, false};
  buildMapScene(map, o, &g);
  const ColoredVertex& v = g.triangles[12 + 6];  // model 9's floor
  EXPECT_EQ(v.r, 255);
  EXPECT_EQ(v.g, 200);
  EXPECT_NE(g.triangles[12].g, 200);
}

TEST(MapScene, AClickPicksSelectsTheModelAndAMissClearsOnlyThePick) {
  facet::test::TempDir tmp;
  maps::MapDatabase::create(tmp / "hand.facetmap", handMap());
  StudioModel model;
  ASSERT_TRUE(model.map().openMap(tmp / "hand.facetmap")) << model.map().lastMessage();
  SceneView& sv = model.view().scene;
  sv.mode = SceneMode::Map;
  SceneGeometry g;
  ScenePickIndex index;
  buildMapScene(*model.map().map(), sv.options, &g, &index);
  auto click = [&](const Eigen::Vector3f& o, const Eigen::Vector3f& d) {
    return applyPick(pickFeature(index, o, d, 0.01f), &sv, model.map().selectedId(),
                     [&](int id) { model.map().selectModel(id); });
  };
  // Model 9's wall: picked, and model 9 selected in the map editor.
  EXPECT_TRUE(click(Eigen::Vector3f(5.2f, 0.1f, 0), Eigen::Vector3f(0, 0, 1)));
  EXPECT_EQ(sv.options.picked, (FeatureRef{FeatureRef::Kind::Surface, 9, 0, false}));
  EXPECT_EQ(model.map().selectedId(), 9);
  // The same click again changes nothing.
  EXPECT_FALSE(click(Eigen::Vector3f(5.2f, 0.1f, 0), Eigen::Vector3f(0, 0, 1)));
  // Empty space: the pick goes, the selection stays.
  EXPECT_TRUE(click(Eigen::Vector3f(2.5f, 0, 0), Eigen::Vector3f(0, 0, 1)));
  EXPECT_FALSE(sv.options.picked.valid());
  EXPECT_EQ(model.map().selectedId(), 9);
  // In Hypothesis mode a pick selects nothing in the map.
  sv.mode = SceneMode::Hypothesis;
  click(Eigen::Vector3f(0.2f, 0.1f, 0), Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(sv.options.picked.model_id, 4);
  EXPECT_EQ(model.map().selectedId(), 9);
}

TEST(MapScene, ViewRayGoesThroughThePixel) {
  const render::ViewCamera cam =
      render::ViewCamera::lookAt(Eigen::Vector3f(0, 0, 5), Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitY());
  Eigen::Vector3f o, d;
  viewRay(cam, 200, 100, 400, 200, &o, &d);  // the centre
  EXPECT_LT((d - Eigen::Vector3f(0, 0, -1)).norm(), 1e-5f);
  viewRay(cam, 400, 0, 400, 200, &o, &d);  // top-right corner: +x, +y
  EXPECT_GT(d.x(), 0);
  EXPECT_GT(d.y(), 0);
  EXPECT_NEAR(d.y() / -d.z(), std::tan(cam.fov_y_rad / 2), 1e-4f);
}

TEST(MapScene, HypothesisLinksMatchedCentroidsAndMidpointsAndMovesTheQuery) {
  const LocalModel model = handModel(4, Eigen::Vector3d::Zero());
  LocalModel query = handModel(-1, Eigen::Vector3d::Zero());
  std::swap(query.surfaces[0], query.surfaces[1]);  // the query's wall is its surface 1
  Hypothesis h;
  h.model = 4;
  h.T_model_query.translation() = Eigen::Vector3d(0.1, 0, -0.2);
  recognition::FeatureMatch wall, line, neighbour;
  wall.query = 1, wall.model = 0, wall.direction_llr = 2;
  line.query = 0, line.model = 0, line.position_llr = -1;
  neighbour.query = 0, neighbour.model = 7;  // a neighbouring local model's surface: not drawn
  h.surfaces = {wall, neighbour};
  h.lines = {line};
  MapSceneOptions o = bare();
  SceneGeometry g;
  ScenePickIndex index;
  buildHypothesisScene(model, query, h, PinholeIntrinsics{640, 480, 525, 525, 319.5, 239.5}, o, &g, &index);
  // Model then query features: 12 + 12 triangle vertices; lines: 2 + 2 features, 2 links.
  ASSERT_EQ(g.triangles.size(), 24u);
  ASSERT_EQ(g.lines.size(), 2u + 2u + 2u * 2u);
  // The query's features are moved and translucent.
  const Eigen::Vector3f t = h.T_model_query.translation().cast<float>();
  const ModelSurface& q_floor = query.surfaces[0];
  EXPECT_LT((pos(g.triangles[12]) - (q_floor.centroid_m.cast<float>() + t)).norm(), 1.5f);
  EXPECT_EQ(g.triangles[12].a, kQueryAlpha);
  EXPECT_EQ(g.triangles[0].a, 255);
  // Link 1: the query's wall centroid (moved) to the model's wall centroid, green (llr > 0).
  const ColoredVertex* link = &g.lines[4];
  EXPECT_LT((pos(link[0]) - (query.surfaces[1].centroid_m.cast<float>() + t)).norm(), 1e-5f);
  EXPECT_LT((pos(link[1]) - model.surfaces[0].centroid_m.cast<float>()).norm(), 1e-5f);
  EXPECT_GT(link[0].g, link[0].r);
  // Link 2: line midpoints, red (llr < 0).
  const Eigen::Vector3f mid(0, 1, 3);
  EXPECT_LT((pos(link[2]) - (mid + t)).norm(), 1e-5f);
  EXPECT_LT((pos(link[3]) - mid).norm(), 1e-5f);
  EXPECT_GT(link[2].r, link[2].g);
  // The query's features are picked as the query's.
  const PickHit hit = pickFeature(index, Eigen::Vector3f(0.3f, 0.3f, -1), Eigen::Vector3f(0, 0, 1), 0.01f);
  ASSERT_TRUE(hit.hit());
  EXPECT_TRUE(hit.feature.query) << "the moved query wall is 0.2 m nearer";
  EXPECT_EQ(hit.feature.index, 1);
}

TEST(MapScene, FramingLooksAtTheMapFromAbove) {
  const Map map = handMap();
  SceneGeometry g;
  buildMapScene(map, MapSceneOptions(), &g);
  EXPECT_LT((mapUp(map) - Eigen::Vector3f(0, -1, 0)).norm(), 1e-5f) << "cameras' -y";
  const render::OrbitView v = frameMapView(map, g, 0.9f);
  const Eigen::Vector3f eye = v.eye();
  EXPECT_LT(eye.y(), v.target.y() - 0.5f) << "above (map up is -y)";
  EXPECT_LT(eye.z(), v.target.z()) << "behind the cameras, which look along +z";
}

// [SECTION] through EGL

TEST(MapSceneGl, TranslucentTrianglesBlendOverOpaqueOnesAndGlStateIsTidied) {
  std::unique_ptr<render::GlContext> ctx;
  try {
    ctx = render::createGlContext("egl");
  } catch (const render::RenderUnavailable& e) {
    GTEST_SKIP() << "EGL unavailable: " << e.what();
  }
  SceneGeometry g;
  auto quad = [&](float z, float half, ColoredVertex c) {
    const float xy[6][2] = {{-half, -half}, {half, -half}, {half, half}, {-half, -half}, {half, half}, {-half, half}};
    for (const auto& p : xy) c.x = p[0], c.y = p[1], c.z = z, g.triangles.push_back(c);
  };
  quad(0.f, 1.f, {0, 0, 0, 200, 0, 0, 255});     // opaque red, far
  quad(0.5f, 0.5f, {0, 0, 0, 0, 0, 255, 128});   // half-transparent blue, nearer, smaller
  render::OffscreenTarget target(64, 64);
  render::SceneRenderer renderer;
  renderer.upload(g);
  EXPECT_EQ(renderer.triangleCount(), 4u);
  EXPECT_EQ(renderer.translucentTriangleCount(), 2u);
  target.bind();
  render::DrawStyle style;
  style.background_rgb = Eigen::Vector3f::Zero();
  renderer.draw(render::ViewCamera::lookAt(Eigen::Vector3f(0, 0, 3), Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitY()),
                64, 64, style);
  EXPECT_FALSE(glIsEnabled(GL_DEPTH_TEST));
  EXPECT_FALSE(glIsEnabled(GL_BLEND));
  GLboolean depth_writes = GL_FALSE;
  glGetBooleanv(GL_DEPTH_WRITEMASK, &depth_writes);
  EXPECT_TRUE(depth_writes);
  const cv::Mat bgr = target.readBgr();
  const cv::Vec3b centre = bgr.at<cv::Vec3b>(32, 32), edge = bgr.at<cv::Vec3b>(32, 14), corner = bgr.at<cv::Vec3b>(1, 1);
  EXPECT_NEAR(centre[2], 100, 6) << "red seen through the blue at half weight";
  EXPECT_NEAR(centre[0], 128, 6);
  EXPECT_NEAR(edge[2], 200, 2) << "only the red quad here";
  EXPECT_EQ(edge[0], 0);
  EXPECT_EQ(corner[2], 0) << "background";
}

TEST(MapSceneGl, SmallMapWithAPickedSurfaceMatchesTheGolden) {
  facet::test::TempDir tmp;
  Map map = handMap();
  map.models[1].surfaces[1].ignored = true;
  map.models[0].surfaces[0].descriptor = {{2, 5, 20, 40}, {0.25f, 0.4f, 0.15f, 0.2f}, 1200};
  maps::MapDatabase::create(tmp / "hand.facetmap", map);
  StudioModel model;
  ASSERT_TRUE(model.map().openMap(tmp / "hand.facetmap")) << model.map().lastMessage();
  model.view().left = LeftPanel::Map;
  model.view().scene.mode = SceneMode::Map;
  model.view().scene.options.color_by = ColorBy::Segment;
  model.view().scene.options.picked = {FeatureRef::Kind::Surface, 4, 0, false};
  ASSERT_TRUE(model.map().selectModel(4));
  StudioOptions o = facet::test::headlessOptions(4);
  RUN_HEADLESS_OR_SKIP(r, model, o);
  ASSERT_EQ(r.last_frame_bgr.size(), cv::Size(1280, 800));
  facet::test::saveForInspection(r.last_frame_bgr, "studio-map-scene-small.png");
  // The pick is kept (the map did not change) and the scene was drawn once.
  EXPECT_EQ(model.view().scene.options.picked.model_id, 4);
  EXPECT_LE(r.scenes_drawn, 3u);
  // Leave out the two overlay lines at the bottom: they hold the draw time.
  cv::Rect view = r.viewport_rect_px;
  view.height -= 64;
  facet::test::expectMatchesGolden(r.last_frame_bgr(view).clone(), "studio_map_scene_small.png");
}

// The localisation debugger's hypothesis in Hypothesis mode: the model's
// features, the query's moved over them, correspondence lines, and the
// picked query surface in the inspector. Checked loosely, saved for a look.
TEST(MapSceneGl, HypothesisModeShowsModelQueryAndTheirLinks) {
  const LocalModel lm = handModel(4, Eigen::Vector3d::Zero());
  LocalModel query = handModel(-1, Eigen::Vector3d::Zero());
  Hypothesis h;
  h.model = 4;
  h.T_model_query.linear() = Eigen::AngleAxisd(0.08, Eigen::Vector3d::UnitY()).toRotationMatrix();
  h.T_model_query.translation() = Eigen::Vector3d(0.15, 0.05, -0.1);
  recognition::FeatureMatch m0, m1, l0;
  m0.query = 0, m0.model = 0, m0.direction_llr = 3;
  m1.query = 1, m1.model = 1, m1.position_llr = -2;
  l0.query = 0, l0.model = 0, l0.direction_llr = 1;
  h.surfaces = {m0, m1};
  h.lines = {l0};
  StudioModel model;
  SceneView& sv = model.view().scene;
  sv.mode = SceneMode::Hypothesis;
  sv.hypothesis = {&lm, &query, &h, PinholeIntrinsics{640, 480, 525, 525, 319.5, 239.5}, 1};
  sv.options.picked = {FeatureRef::Kind::Surface, -1, 0, true};
  StudioOptions o = facet::test::headlessOptions(4);
  RUN_HEADLESS_OR_SKIP(r, model, o);
  facet::test::saveForInspection(r.last_frame_bgr, "studio-map-scene-hypothesis.png");
  EXPECT_TRUE(sv.options.picked.query) << "the pick survives while the hypothesis stays";
  cv::Mat gray, view = r.last_frame_bgr(r.viewport_rect_px);
  cv::cvtColor(view, gray, cv::COLOR_BGR2GRAY);
  cv::Scalar mean, stddev;
  cv::meanStdDev(gray, mean, stddev);
  EXPECT_GT(stddev[0], 15.0) << "the hypothesis view looks blank";
}

// Real data: the 7-Scenes map (frames 0:500, as `facet map build`) in Map
// mode beside its recording, with the current frame's cloud at its pose.
// Checked loosely and saved for a look (studio-map-scene-7scenes.png).
TEST(MapSceneGl, SevenScenesMapInMapMode) {
  const fs::path dir = facet::test::kitchenDir();
  FACET_SKIP_WITHOUT_DATA(dir);
  const std::unique_ptr<Recording> rec = facet::openRecording(dir, facet::test::kitchenOptions());
  recognition::FrameProcessorOptions processing = recognition::frameProcessorOptionsFromParams(ParamSet(), "HSV16S");
  processing.map_extras = true;
  recognition::MapBuildOptions build;
  build.first = 0, build.last = 499;
  facet::test::TempDir tmp;
  const Map built = recognition::buildMap(*rec, processing, build);
  ASSERT_GE(built.models.size(), 5u);
  maps::MapDatabase::create(tmp / "kitchen.facetmap", built);

  StudioModel model;
  ASSERT_TRUE(model.openRecording(dir, facet::test::kitchenOptions())) << model.openError();
  model.setFrame(250);
  model.view().left = LeftPanel::Map;
  ASSERT_TRUE(model.map().openMap(tmp / "kitchen.facetmap")) << model.map().lastMessage();
  model.view().scene.mode = SceneMode::Map;
  model.view().scene.cloud = true;
  ASSERT_TRUE(model.map().selectModel(model.map().map()->models[3].id));
  StudioOptions o = facet::test::headlessOptions(4);
  RUN_HEADLESS_OR_SKIP(r, model, o);
  facet::test::saveForInspection(r.last_frame_bgr, "studio-map-scene-7scenes.png");
  // Most of the view shows the map, not the background.
  const cv::Mat view = r.last_frame_bgr(r.viewport_rect_px);
  cv::Mat bg_diff;
  cv::absdiff(view, cv::Scalar(0.14 * 255, 0.12 * 255, 0.11 * 255), bg_diff);
  cv::Mat gray;
  cv::cvtColor(bg_diff, gray, cv::COLOR_BGR2GRAY);
  EXPECT_GT(double(cv::countNonZero(gray > 12)) / double(gray.total()), 0.25) << "the map fills too little of the view";
  EXPECT_EQ(model.view().scene.mode, SceneMode::Map);
}


// A real click in the 3-D view, through the scripted mouse: on a drawn
// surface it picks that surface and selects its local model in the map
// editor; on the empty background it clears the pick and keeps the selection.
TEST(MapSceneGl, ScriptedClickInTheViewPicksAndSelects) {
  facet::test::TempDir tmp;
  maps::MapDatabase::create(tmp / "hand.facetmap", handMap());
  StudioModel model;
  ASSERT_TRUE(model.map().openMap(tmp / "hand.facetmap")) << model.map().lastMessage();
  model.view().scene.mode = SceneMode::Map;
  model.view().scene.options.color_by = ColorBy::Segment;
  auto run = [&](const std::string& text) {
    return runStudio(model, facet::test::headlessScriptOptions(text, tmp / "s.script"));
  };
  StudioRunResult first;
  try {
    first = run("wait 4\n");
  } catch (const render::RenderUnavailable& e) {
    GTEST_SKIP() << "EGL unavailable: " << e.what();
  }
  // A drawn pixel near the view's centre and a background pixel, away from
  // the toolbar (top) and the overlays (bottom).
  const cv::Rect v = first.viewport_rect_px;
  const cv::Vec3b bg = first.last_frame_bgr.at<cv::Vec3b>(v.y + 45, v.x + v.width - 5);
  auto differs = [&](int x, int y) {
    const cv::Vec3b c = first.last_frame_bgr.at<cv::Vec3b>(y, x);
    return std::abs(c[0] - bg[0]) + std::abs(c[1] - bg[1]) + std::abs(c[2] - bg[2]) > 60;
  };
  cv::Point hit(-1, -1), miss(-1, -1);
  const cv::Point centre(v.x + v.width / 2, v.y + v.height / 2);
  for (int r = 0; r < v.height / 2 - 70 && hit.x < 0; r += 3)
    for (int dx = -r; dx <= r && hit.x < 0; dx += 3)
      for (int dy : {-r, r})
        if (hit.x < 0 && differs(centre.x + dx, centre.y + dy)) hit = {centre.x + dx, centre.y + dy};
  for (int x = v.x + 10; x < v.x + v.width - 10 && miss.x < 0; x += 7)
    if (!differs(x, v.y + 60) && !differs(x + 6, v.y + 66)) miss = {x + 3, v.y + 63};
  ASSERT_GE(hit.x, 0) << "nothing drawn near the centre of " << v;
  ASSERT_GE(miss.x, 0);

  const StudioRunResult picked = run("click-at " + std::to_string(hit.x) + " " + std::to_string(hit.y) + "\nwait 3\n");
  ASSERT_EQ(picked.script_error, "");
  const FeatureRef ref = model.view().scene.options.picked;
  ASSERT_TRUE(ref.valid()) << "the click at " << hit << " picked nothing";
  EXPECT_EQ(model.map().selectedId(), ref.model_id) << "picking selects the feature's local model";

  const StudioRunResult cleared = run("click-at " + std::to_string(miss.x) + " " + std::to_string(miss.y) + "\nwait 3\n");
  ASSERT_EQ(cleared.script_error, "");
  EXPECT_FALSE(model.view().scene.options.picked.valid()) << "a click on the background clears the pick";
  EXPECT_EQ(model.map().selectedId(), ref.model_id) << "and keeps the selected local model";
}

}  // namespace
}  // namespace facet::ui
