// glTF export (maps/gltf_export.h): a small synthetic map and one
// localisation result written, loaded back with tinygltf and checked (node
// tree, poses through the documented root rotation, primitive modes,
// accessor counts and bounds, extras), the Khronos validator run on the
// files when node and the gltf-validator module are there, and (when the
// shared data is present) the 7-Scenes keyframe map and a localisation.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/params.h"
#include "core/point_cloud.h"
#include "core/recognition/map_builder.h"
#include "core/recognition/model_builder.h"
#include "core/recognition/recognizer.h"
#include "core/recording.h"
#include "gltf/gltf_test_support.h"
#include "gltf/synthetic_map.h"
#include "maps/gltf_export.h"
#include "test_support.h"

namespace facet {
namespace {

namespace fs = std::filesystem;
using namespace recognition;
using namespace gltf_test;
using namespace gltf_test::synthetic;

// ------------------------------------------------------------ map export

TEST(GltfExport, MapRoundTripsThroughTinygltf) {
  test::TempDir tmp;
  const Map map = syntheticMap();
  ColouredPoints cloud;
  cloud.model_id = 11;
  cloud.points_model_m = {{0, 0, 1}, {0.5f, -0.2f, 2}, {NAN, 0, 1}, {-1, 0.3f, 3}, {0.1f, 0.1f, 1.5f}};
  cloud.rgb = {{255, 0, 0}, {0, 255, 0}, {1, 2, 3}, {0, 0, 255}, {9, 9, 9}};
  exportMapGltf(map, tmp / "map.gltf", {}, {cloud});
  const tinygltf::Model g = load(tmp / "map.gltf");

  // Root, then per model: node, "surfaces", one per surface, "lines" (models
  // with lines), "frusta", "points" (model 11's cloud).
  ASSERT_EQ(g.scenes.size(), 1u);
  ASSERT_EQ(g.scenes[0].nodes.size(), 1u);
  EXPECT_EQ(g.nodes.size(), 1u + (1 + 1 + 4 + 1 + 1) + (1 + 1 + 2 + 1 + 1 + 1) + (1 + 1 + 1 + 1));
  const int root = g.scenes[0].nodes[0];
  const tinygltf::Node& r = g.nodes[size_t(root)];
  EXPECT_EQ(r.name, "map");
  ASSERT_EQ(r.children.size(), 3u);
  EXPECT_EQ(r.extras.Get("frame_rule").Get<std::string>(), "first camera");
  EXPECT_EQ(r.extras.Get("source").Get<std::string>(), "synthetic test map");
  EXPECT_EQ(r.extras.Get("descriptor").Get<std::string>(), "HSV16S");
  EXPECT_EQ(r.extras.Get("camera").Get("fx").GetNumberAsDouble(), 525.0);
  EXPECT_EQ(r.extras.Get("model_count").GetNumberAsInt(), 3);

  // The documented rule: the first camera's axes become glTF's.
  const Eigen::Matrix3d R_gltf_map = gltfFromMapRotation(map);
  EXPECT_TRUE(nodeTransform(r).linear().isApprox(R_gltf_map, 1e-9));
  EXPECT_TRUE(nodeTransform(r).translation().isZero(1e-12));
  EXPECT_TRUE((R_gltf_map * map.models[0].T_map_model.linear()).isApprox(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix(), 1e-9));
  for (size_t k = 0; k < map.models.size(); ++k) {
    const LocalModel& m = map.models[k];
    const tinygltf::Node& n = g.nodes[size_t(r.children[k])];
    SCOPED_TRACE(m.name);
    EXPECT_EQ(n.name, m.name);
    const Eigen::Isometry3d world = nodeTransform(r) * nodeTransform(n);
    Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
    expected.linear() = R_gltf_map;
    expected = expected * m.T_map_model;
    EXPECT_LT((world.matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_EQ(n.extras.Get("id").GetNumberAsInt(), m.id);
    EXPECT_EQ(n.extras.Get("name").Get<std::string>(), m.name);
    EXPECT_EQ(n.extras.Get("surface_count").GetNumberAsInt(), int(m.surfaces.size()));
  }
  const tinygltf::Node& a = g.nodes[size_t(r.children[0])];
  ASSERT_TRUE(a.extras.Get("tags").IsArray());
  EXPECT_EQ(a.extras.Get("tags").Get(1).Get<std::string>(), "north wall");
  EXPECT_EQ(a.extras.Get("notes").Get<std::string>(), "the first place");
  EXPECT_FALSE(g.nodes[size_t(r.children[1])].extras.Has("tags")) << "no tags: no key";

  // Surfaces: an outline (4 of 5 triangles valid), the extent quad, the
  // ignored one grey and translucent, the labelled one named after it.
  const int surfaces = child(g, r.children[0], "surfaces");
  ASSERT_GE(surfaces, 0);
  ASSERT_EQ(g.nodes[size_t(surfaces)].children.size(), 4u);
  const tinygltf::Node& s0 = g.nodes[size_t(g.nodes[size_t(surfaces)].children[0])];
  EXPECT_EQ(s0.name, "surface 0");
  ASSERT_GE(s0.mesh, 0);
  const tinygltf::Primitive& p0 = g.meshes[size_t(s0.mesh)].primitives.at(0);
  EXPECT_EQ(p0.mode, TINYGLTF_MODE_TRIANGLES);
  EXPECT_EQ(g.accessors[size_t(p0.indices)].count, 9u);
  EXPECT_EQ(g.accessors[size_t(p0.indices)].componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  const auto pos0 = readVec3(g, p0.attributes.at("POSITION"));
  ASSERT_EQ(pos0.size(), 5u);
  for (size_t i = 0; i < 5; ++i) EXPECT_TRUE(pos0[i].isApprox(map.models[0].surfaces[0].outline_m[i], 1e-6f));
  expectBoundsMatch(g, p0.attributes.at("POSITION"));
  ASSERT_TRUE(p0.attributes.count("NORMAL"));
  EXPECT_TRUE(readVec3(g, p0.attributes.at("NORMAL"))[0].isApprox(Eigen::Vector3f(0, 0, -1)));
  EXPECT_TRUE(g.materials[size_t(p0.material)].doubleSided);
  EXPECT_EQ(s0.extras.Get("index").GetNumberAsInt(), 0);
  EXPECT_EQ(s0.extras.Get("geometry").Get<std::string>(), "outline");
  EXPECT_DOUBLE_EQ(s0.extras.Get("rho_m").GetNumberAsDouble(), -3.0);
  EXPECT_DOUBLE_EQ(s0.extras.Get("n").Get(2).GetNumberAsDouble(), -1.0);
  EXPECT_DOUBLE_EQ(s0.extras.Get("area_m2").GetNumberAsDouble(), 0.45);
  EXPECT_EQ(s0.extras.Get("pixel_count").GetNumberAsInt(), 1234);
  EXPECT_FALSE(s0.extras.Get("ignored").Get<bool>());

  const tinygltf::Node& s1 = g.nodes[size_t(g.nodes[size_t(surfaces)].children[1])];
  EXPECT_EQ(s1.extras.Get("geometry").Get<std::string>(), "extent");
  const tinygltf::Primitive& p1 = g.meshes[size_t(s1.mesh)].primitives.at(0);
  EXPECT_EQ(g.accessors[size_t(p1.indices)].count, 6u);
  const ModelSurface& floor = map.models[0].surfaces[1];
  const auto quad = readVec3(g, p1.attributes.at("POSITION"));
  ASSERT_EQ(quad.size(), 4u);
  for (const auto& q : quad) {
    const Eigen::Vector3d in_plane = floor.R_model_surface.transpose() * (q.cast<double>() - floor.centroid_m);
    EXPECT_NEAR(in_plane.z(), 0, 1e-6);
    EXPECT_TRUE(std::abs(in_plane.x() + 0.4) < 1e-6 || std::abs(in_plane.x() - 0.5) < 1e-6);
    EXPECT_TRUE(std::abs(in_plane.y() + 0.3) < 1e-6 || std::abs(in_plane.y() - 0.2) < 1e-6);
  }
  const tinygltf::Node& s2 = g.nodes[size_t(g.nodes[size_t(surfaces)].children[2])];
  EXPECT_TRUE(s2.extras.Get("ignored").Get<bool>());
  const tinygltf::Material& grey = g.materials[size_t(g.meshes[size_t(s2.mesh)].primitives[0].material)];
  EXPECT_EQ(grey.alphaMode, "BLEND");
  EXPECT_LT(grey.pbrMetallicRoughness.baseColorFactor[3], 1.0);
  const tinygltf::Node& s3 = g.nodes[size_t(g.nodes[size_t(surfaces)].children[3])];
  EXPECT_EQ(s3.name, "surface 3 table");
  EXPECT_EQ(s3.extras.Get("label").Get<std::string>(), "table");
  EXPECT_NE(p0.material, g.meshes[size_t(s3.mesh)].primitives[0].material) << "a colour per segment";

  // Lines: one LINES primitive per (type, ignored), unlit.
  const int lines = child(g, r.children[0], "lines");
  ASSERT_GE(lines, 0);
  const auto& lp = g.meshes[size_t(g.nodes[size_t(lines)].mesh)].primitives;
  ASSERT_EQ(lp.size(), 4u);
  int ignored_groups = 0;
  for (const auto& p : lp) {
    EXPECT_EQ(p.mode, TINYGLTF_MODE_LINE);
    EXPECT_EQ(p.indices, -1);
    EXPECT_EQ(g.accessors[size_t(p.attributes.at("POSITION"))].count, 2u);
    expectBoundsMatch(g, p.attributes.at("POSITION"));
    EXPECT_TRUE(g.materials[size_t(p.material)].extensions.count("KHR_materials_unlit"));
    if (p.extras.Get("ignored").Get<bool>()) {
      ++ignored_groups;
      EXPECT_EQ(p.extras.Get("labels").Get("3").Get<std::string>(), "moved chair");
    }
  }
  EXPECT_EQ(ignored_groups, 1);
  EXPECT_EQ(lp[0].extras.Get("type").Get<std::string>(), "occluding");
  EXPECT_EQ(g.extensionsUsed, std::vector<std::string>{"KHR_materials_unlit"});
  EXPECT_LT(child(g, r.children[2], "lines"), 0) << "a model without lines has no lines node";

  // Frusta: 6 vertices and 10 segments per source image, in the model frame.
  const int frusta = child(g, r.children[0], "frusta");
  ASSERT_GE(frusta, 0);
  const auto& fp = g.meshes[size_t(g.nodes[size_t(frusta)].mesh)].primitives.at(0);
  EXPECT_EQ(fp.mode, TINYGLTF_MODE_LINE);
  EXPECT_EQ(g.accessors[size_t(fp.attributes.at("POSITION"))].count, 12u);
  EXPECT_EQ(g.accessors[size_t(fp.indices)].count, 40u);
  const auto fv = readVec3(g, fp.attributes.at("POSITION"));
  EXPECT_TRUE(fv[0].isZero()) << "the reference camera's centre";
  EXPECT_NEAR(fv[1].z(), 0.3f, 1e-6f) << "frustum_depth_m";
  EXPECT_TRUE(fv[6].isApprox(map.models[0].T_model_source[1].translation().cast<float>()));
  const int frusta_c = child(g, r.children[2], "frusta");
  ASSERT_GE(frusta_c, 0);
  EXPECT_EQ(g.accessors[size_t(g.meshes[size_t(g.nodes[size_t(frusta_c)].mesh)].primitives[0].attributes.at("POSITION"))].count, 6u);

  // The cloud: POINTS with normalised RGB bytes, the NaN point left out.
  const int points = child(g, r.children[1], "points");
  ASSERT_GE(points, 0);
  const auto& pp = g.meshes[size_t(g.nodes[size_t(points)].mesh)].primitives.at(0);
  EXPECT_EQ(pp.mode, TINYGLTF_MODE_POINTS);
  EXPECT_EQ(g.accessors[size_t(pp.attributes.at("POSITION"))].count, 4u);
  expectBoundsMatch(g, pp.attributes.at("POSITION"));
  const tinygltf::Accessor& col = g.accessors[size_t(pp.attributes.at("COLOR_0"))];
  EXPECT_EQ(col.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE);
  EXPECT_EQ(col.type, TINYGLTF_TYPE_VEC3);
  EXPECT_TRUE(col.normalized);
  EXPECT_EQ(col.count, 4u);
  const auto& cv = g.bufferViews[size_t(col.bufferView)];
  EXPECT_EQ(g.buffers[0].data[cv.byteOffset + 3 * 4 + 2], 9) << "the last point's blue, 4-byte stride";
  EXPECT_LT(child(g, r.children[0], "points"), 0);
}

TEST(GltfExport, BinaryByExtensionOrOptionAndOptions) {
  test::TempDir tmp;
  const Map map = syntheticMap();
  exportMapGltf(map, tmp / "map.GLB");
  GltfExportOptions o;
  o.binary = true;
  exportMapGltf(map, tmp / "map.bin", o);
  for (const char* name : {"map.GLB", "map.bin"}) {
    std::ifstream in(tmp / name, std::ios::binary);
    char magic[4] = {};
    in.read(magic, 4);
    EXPECT_EQ(std::string(magic, 4), "glTF") << name;
    EXPECT_EQ(load(tmp / name).nodes.size(), 19u) << name;
  }
  EXPECT_FALSE(fs::exists(tmp / "map.GLB.tmp"));

  // Skipping ignored features and the optional parts; mean colours.
  o = {};
  o.skip_ignored = true, o.lines = false, o.frusta = false;
  o.surface_colour = GltfExportOptions::SurfaceColour::kMean;
  exportMapGltf(map, tmp / "lean.gltf", o);
  const tinygltf::Model g = load(tmp / "lean.gltf");
  EXPECT_EQ(g.nodes.size(), 1u + (1 + 1 + 3) + (1 + 1 + 2) + (1 + 1 + 1));
  for (const auto& n : g.nodes) EXPECT_TRUE(n.name != "lines" && n.name != "frusta") << n.name;
  const int s = child(g, g.nodes[0].children[0], "surfaces");
  const tinygltf::Node& floor = g.nodes[size_t(g.nodes[size_t(s)].children[1])];
  ASSERT_EQ(floor.extras.Get("index").GetNumberAsInt(), 1);
  const auto& f = g.materials[size_t(g.meshes[size_t(floor.mesh)].primitives[0].material)].pbrMetallicRoughness.baseColorFactor;
  EXPECT_NEAR(f[0], std::pow((0.8 + 0.055) / 1.055, 2.4), 1e-6) << "sRGB mean colour stored linear";
  EXPECT_NEAR(f[2], std::pow((0.2 + 0.055) / 1.055, 2.4), 1e-6);
}

// A segment with more vertices than 16-bit indices can name.
TEST(GltfExport, LargeOutlineTakes32BitIndices) {
  Map map;
  map.models.emplace_back();
  ModelSurface s = surface({0, 0, -1}, {0, 0, 2}, false);
  const int n = 70000;
  s.outline_m.push_back(Eigen::Vector3f(0, 0, 2));
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    s.outline_m.push_back(Eigen::Vector3f(float(std::cos(a)), float(std::sin(a)), 2));
    s.outline_triangles.insert(s.outline_triangles.end(), {0, uint32_t(k + 1), uint32_t((k + 1) % n + 1)});
  }
  map.models[0].surfaces.push_back(s);
  test::TempDir tmp;
  exportMapGltf(map, tmp / "big.glb");
  const tinygltf::Model g = load(tmp / "big.glb");
  const int group = child(g, g.nodes[0].children[0], "surfaces");
  const auto& p = g.meshes[size_t(g.nodes[size_t(g.nodes[size_t(group)].children[0])].mesh)].primitives[0];
  EXPECT_EQ(g.accessors[size_t(p.indices)].componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  EXPECT_EQ(g.accessors[size_t(p.indices)].count, size_t(3 * n));
  EXPECT_EQ(g.accessors[size_t(p.attributes.at("POSITION"))].count, size_t(n + 1));
}

TEST(GltfExport, GravityPointsDownTheYAxis) {
  Map map = syntheticMap();
  const Eigen::Vector3d g_map = Eigen::Vector3d(0.1, -0.2, -1).normalized();
  for (auto& m : map.models) m.gravity = m.T_map_model.linear().transpose() * g_map;
  const Eigen::Matrix3d R = gltfFromMapRotation(map);
  EXPECT_TRUE((R * R.transpose()).isIdentity(1e-12));
  EXPECT_NEAR(R.determinant(), 1, 1e-12);
  EXPECT_TRUE((R * g_map).isApprox(Eigen::Vector3d(0, -1, 0), 1e-12));
  // The first camera's optical axis, made level, looks down -Z.
  const Eigen::Vector3d f = R * map.models[0].T_map_model.linear().col(2);
  EXPECT_NEAR(f.x(), 0, 1e-12);
  EXPECT_LT(f.z(), 0);
  test::TempDir tmp;
  exportMapGltf(map, tmp / "g.glb");
  const tinygltf::Model g = load(tmp / "g.glb");
  EXPECT_EQ(g.nodes[0].extras.Get("frame_rule").Get<std::string>(), "gravity");
  EXPECT_TRUE(nodeTransform(g.nodes[0]).linear().isApprox(R, 1e-9));
  EXPECT_TRUE(g.nodes[size_t(g.nodes[0].children[0])].extras.Has("gravity"));
}

TEST(GltfExport, EmptyMapAndErrors) {
  test::TempDir tmp;
  Map empty;
  exportMapGltf(empty, tmp / "empty.gltf");
  const tinygltf::Model g = load(tmp / "empty.gltf");
  EXPECT_EQ(g.nodes.size(), 1u);
  EXPECT_TRUE(g.buffers.empty());
  const Map map = syntheticMap();
  EXPECT_INPUT_ERROR(exportMapGltf(map, tmp / "no-such-folder" / "m.gltf"), "no-such-folder", "does not exist");
  ColouredPoints stray;
  stray.model_id = 12;
  EXPECT_INPUT_ERROR(exportMapGltf(map, tmp / "m.gltf", {}, {stray}), "m.gltf", "local model 12");
  ColouredPoints bad;
  bad.model_id = 10;
  bad.points_model_m = {{0, 0, 1}, {0, 0, 2}};
  bad.rgb = {{1, 2, 3}};
  EXPECT_INPUT_ERROR(exportMapGltf(map, tmp / "m.gltf", {}, {bad}), "2 points but 1 colours");
  EXPECT_FALSE(fs::exists(tmp / "m.gltf"));
}

// ------------------------------------------------------------ localisation

// Model 11's features seen from a query pose, a hypothesis matching them
// (and one surface of the neighbouring model 10).
struct SyntheticLocalisation {
  Map map = syntheticMap();
  LocalModel query;
  RecognitionResult result;
  Eigen::Isometry3d T_model_query = pose(12, {0.3, 1, 0}, {0.1, -0.05, 0.2});
  SyntheticLocalisation() {
    const LocalModel& m = map.models[1];
    const Eigen::Isometry3d T_query_model = T_model_query.inverse();
    query.name = "frame-000600";
    for (const auto& s : m.surfaces) {
      ModelSurface q = s;
      q.n = T_query_model.linear() * s.n;
      q.centroid_m = T_query_model * s.centroid_m;
      q.rho_m = q.n.dot(q.centroid_m);
      q.R_model_surface = T_query_model.linear() * s.R_model_surface;
      q.outline_m.clear(), q.outline_triangles.clear();  // queries have none
      query.surfaces.push_back(q);
    }
    for (const auto& l : m.lines) {
      ModelLine q = l;
      q.p0_m = T_query_model * l.p0_m, q.p1_m = T_query_model * l.p1_m;
      query.lines.push_back(q);
    }
    Hypothesis h;
    h.model = 1;
    h.T_model_query = T_model_query;
    h.score = 42.5, h.posterior = 0.9, h.refined = true;
    FeatureMatch fm;
    fm.query = 0, fm.model = 0, fm.direction_llr = 3;
    h.surfaces.push_back(fm);
    fm.query = 1, fm.model = 1;
    h.surfaces.push_back(fm);
    fm.query = 0, fm.model = 2, fm.neighbour_model = 0, fm.neighbour_surface = 0;  // model 10's wall
    h.surfaces.push_back(fm);
    FeatureMatch lm;
    lm.query = 0, lm.model = 0, lm.position_llr = 1.5;
    h.lines.push_back(lm);
    result.known = true;
    result.decision = "recognised: local model frame-000057";
    result.model = 1, result.score = h.score, result.posterior = h.posterior;
    result.T_model_query = T_model_query;
    result.T_map_query = m.T_map_model * T_model_query;
    result.ranked = {h, h};
    result.ranked[1].score = 3;
    result.generated = 77;
  }
};

TEST(GltfExport, LocalisationResult) {
  test::TempDir tmp;
  const SyntheticLocalisation s;
  ColouredPoints qc;
  qc.points_model_m = {{0, 0, 1}, {0.2f, 0, 1}};
  exportLocalizationGltf(s.map, s.query, s.result, 0, tmp / "loc.gltf", {}, &qc);
  const tinygltf::Model g = load(tmp / "loc.gltf");
  const tinygltf::Node& r = g.nodes[size_t(g.scenes[0].nodes[0])];
  ASSERT_EQ(r.children.size(), 3u) << "the model, the neighbour it matched, the query";
  const tinygltf::Node& model = g.nodes[size_t(r.children[0])];
  EXPECT_EQ(model.name, "frame-000057");
  EXPECT_EQ(g.nodes[size_t(r.children[1])].name, "frame-000000");
  const tinygltf::Node& q = g.nodes[size_t(r.children[2])];
  EXPECT_EQ(q.name, "query");
  Eigen::Isometry3d R = Eigen::Isometry3d::Identity();
  R.linear() = gltfFromMapRotation(s.map);
  const Eigen::Isometry3d expected = R * s.map.models[1].T_map_model * s.T_model_query;
  EXPECT_LT(((nodeTransform(r) * nodeTransform(q)).matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-6);

  const tinygltf::Value& loc = r.extras.Get("localisation");
  EXPECT_TRUE(loc.Get("known").Get<bool>());
  EXPECT_EQ(loc.Get("decision").Get<std::string>(), s.result.decision);
  EXPECT_DOUBLE_EQ(loc.Get("score").GetNumberAsDouble(), 42.5);
  EXPECT_DOUBLE_EQ(loc.Get("posterior").GetNumberAsDouble(), 0.9);
  EXPECT_EQ(loc.Get("hypotheses").GetNumberAsInt(), 2);
  EXPECT_EQ(q.extras.Get("model_id").GetNumberAsInt(), 11);
  EXPECT_FALSE(q.extras.Has("id"));
  EXPECT_EQ(q.extras.Get("role").Get<std::string>(), "query");
  EXPECT_DOUBLE_EQ(q.extras.Get("T_model_query").Get(3).GetNumberAsDouble(), s.T_model_query.translation().x());

  // Query surfaces translucent orange over the extent quads (no outlines).
  const int qs = child(g, r.children[2], "surfaces");
  ASSERT_GE(qs, 0);
  const tinygltf::Node& qs0 = g.nodes[size_t(g.nodes[size_t(qs)].children[0])];
  EXPECT_EQ(qs0.extras.Get("geometry").Get<std::string>(), "extent");
  EXPECT_EQ(g.materials[size_t(g.meshes[size_t(qs0.mesh)].primitives[0].material)].alphaMode, "BLEND");
  EXPECT_GE(child(g, r.children[2], "points"), 0);

  // Matches: segments between matched centroids / midpoints, in the model
  // frame; the query was made from the model, so a pair's ends coincide.
  const int matches = child(g, r.children[0], "matches");
  ASSERT_GE(matches, 0);
  const auto& mp = g.meshes[size_t(g.nodes[size_t(matches)].mesh)].primitives;
  ASSERT_EQ(mp.size(), 2u);
  EXPECT_EQ(mp[0].mode, TINYGLTF_MODE_LINE);
  const auto ends = readVec3(g, mp[0].attributes.at("POSITION"));
  ASSERT_EQ(ends.size(), 6u);
  EXPECT_TRUE(ends[0].isApprox(ends[1], 1e-5f));
  EXPECT_TRUE(ends[0].isApprox(s.map.models[1].surfaces[0].centroid_m.cast<float>(), 1e-6f));
  const Eigen::Vector3d nb = s.map.models[1].T_map_model.inverse() * s.map.models[0].T_map_model *
                             s.map.models[0].surfaces[0].centroid_m;
  EXPECT_TRUE(ends[4].isApprox(nb.cast<float>(), 1e-5f)) << "the neighbour's surface, in this model's frame";
  EXPECT_EQ(mp[0].extras.Get("pairs").Get(2).Get("neighbour_model_id").GetNumberAsInt(), 10);
  EXPECT_EQ(mp[1].extras.Get("kind").Get<std::string>(), "lines");
  const auto line_ends = readVec3(g, mp[1].attributes.at("POSITION"));
  ASSERT_EQ(line_ends.size(), 2u);
  EXPECT_TRUE(line_ends[0].isApprox(line_ends[1], 1e-5f));

  // Another rank; errors.
  exportLocalizationGltf(s.map, s.query, s.result, 1, tmp / "loc1.glb");
  EXPECT_DOUBLE_EQ(load(tmp / "loc1.glb").nodes[0].extras.Get("localisation").Get("rank").GetNumberAsDouble(), 1);
  EXPECT_INPUT_ERROR(exportLocalizationGltf(s.map, s.query, s.result, 2, tmp / "x.gltf"), "x.gltf", "rank 2",
                     "2 hypotheses");
  RecognitionResult other = s.result;
  other.ranked[0].model = 7;
  EXPECT_INPUT_ERROR(exportLocalizationGltf(s.map, s.query, other, 0, tmp / "x.gltf"), "local model index 7");
}

// ------------------------------------------------------------ the Khronos validator

TEST(GltfExport, KhronosValidatorFindsNoErrors) {
  const std::string why = validatorMissing();
  if (!why.empty()) GTEST_SKIP() << why;
  test::TempDir tmp;
  const Map map = syntheticMap();
  ColouredPoints cloud;
  cloud.model_id = 13;
  cloud.points_model_m = {{0, 0, 1}, {0.5f, -0.2f, 2}};
  cloud.rgb = {{255, 0, 0}, {0, 255, 0}};
  exportMapGltf(map, tmp / "map.gltf", {}, {cloud});
  exportMapGltf(map, tmp / "map.glb");
  Map gravity = map;
  for (auto& m : gravity.models) m.gravity = m.T_map_model.linear().transpose() * Eigen::Vector3d(0, 0, -1);
  GltfExportOptions o;
  o.surface_colour = GltfExportOptions::SurfaceColour::kMean;
  o.skip_ignored = true;
  exportMapGltf(gravity, tmp / "gravity.gltf", o);
  exportMapGltf(Map{}, tmp / "empty.gltf");
  const SyntheticLocalisation s;
  exportLocalizationGltf(s.map, s.query, s.result, 0, tmp / "loc.gltf");
  exportLocalizationGltf(s.map, s.query, s.result, 1, tmp / "loc.glb");
  const ValidatorRun v = runValidator({tmp / "map.gltf", tmp / "map.glb", tmp / "gravity.gltf", tmp / "empty.gltf",
                                       tmp / "loc.gltf", tmp / "loc.glb"});
  std::cout << v.output;
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_EQ(v.errors, 0);
  EXPECT_EQ(v.warnings, 0) << v.output;
}

// ------------------------------------------------------------ 7-Scenes

// The protocol's map (keyframes of frames 0-499, the defaults: 15 local
// models) with true gravity, frame 0's coloured cloud, and the localisation
// of frame 500. FACET_GLTF_KEEP=FOLDER keeps the files there
// (7scenes_map.glb, 7scenes_frame500.gltf) for a look in a viewer.
TEST(SevenScenesGltf, KeyframeMapAndALocalisation) {
  const fs::path dir = test::kitchenDir();
  FACET_SKIP_WITHOUT_DATA(dir);
  const auto rec = openRecording(dir, test::kitchenOptions());
  MapBuildOptions mo;
  mo.selection = "keyframes";
  mo.first = 0, mo.last = 499;
  mo.fuse_radius_m = 0;
  mo.threads = 2;
  std::ifstream gin(dir / "gravity-direction.txt");
  ASSERT_TRUE(gin >> mo.gravity_world.x() >> mo.gravity_world.y() >> mo.gravity_world.z());
  mo.gravity_world.normalize();
  const FrameProcessorOptions processing = frameProcessorOptionsFromParams(ParamSet{}, "HSV16S");
  const Map map = buildMap(*rec, processing, mo);
  ASSERT_EQ(map.models.size(), 15u);

  // Frame 0's points, every 4th pixel, in its local model's frame.
  const Frame f0 = rec->load(0);
  OrganizedCloud cloud;
  BackProjector(rec->calibration()).run(f0.depth_raw, &cloud);
  ColouredPoints points;
  points.model_id = map.models[0].id;
  for (int v = 0; v < cloud.height; v += 4)
    for (int u = 0; u < cloud.width; u += 4) {
      const float* p = cloud.at(u, v);
      if (!std::isfinite(p[2])) continue;
      points.points_model_m.emplace_back(p[0], p[1], p[2]);
      const cv::Vec3b c = f0.color_registered.at<cv::Vec3b>(v, u);
      points.rgb.push_back({c[2], c[1], c[0]});
    }

  test::TempDir tmp;
  const char* keep = std::getenv("FACET_GLTF_KEEP");
  const fs::path out = keep && *keep ? fs::path(keep) : tmp.path();
  GltfExportOptions o;
  o.surface_colour = GltfExportOptions::SurfaceColour::kMean;
  exportMapGltf(map, out / "7scenes_map.glb", o, {points});
  const tinygltf::Model g = load(out / "7scenes_map.glb");
  const tinygltf::Node& r = g.nodes[size_t(g.scenes[0].nodes[0])];
  EXPECT_EQ(r.extras.Get("frame_rule").Get<std::string>(), "gravity");
  ASSERT_EQ(r.children.size(), 15u);
  size_t surfaces = 0, lines = 0, triangles = 0, line_segments = 0, outlines = 0;
  for (const auto& m : map.models) surfaces += m.surfaces.size(), lines += m.lines.size();
  for (const auto& n : g.nodes) {
    if (n.mesh < 0) continue;
    for (const auto& p : g.meshes[size_t(n.mesh)].primitives) {
      expectBoundsMatch(g, p.attributes.at("POSITION"));
      if (p.mode == TINYGLTF_MODE_TRIANGLES) triangles += g.accessors[size_t(p.indices)].count / 3;
      if (p.mode == TINYGLTF_MODE_LINE && n.name == "lines")
        line_segments += g.accessors[size_t(p.attributes.at("POSITION"))].count / 2;
    }
    if (n.extras.Has("geometry") && n.extras.Get("geometry").Get<std::string>() == "outline") ++outlines;
  }
  EXPECT_EQ(line_segments, lines);
  EXPECT_GT(outlines, surfaces / 2) << "maps carry outlines";
  Eigen::Isometry3d R = Eigen::Isometry3d::Identity();
  R.linear() = gltfFromMapRotation(map);
  for (size_t k = 0; k < map.models.size(); ++k) {
    const tinygltf::Node& n = g.nodes[size_t(r.children[k])];
    EXPECT_EQ(n.name, map.models[k].name);
    const Eigen::Isometry3d world = nodeTransform(r) * nodeTransform(n);
    EXPECT_LT((world.matrix() - (R * map.models[k].T_map_model).matrix()).cwiseAbs().maxCoeff(), 1e-6) << n.name;
  }
  // Gravity (world) points down glTF's -Y.
  EXPECT_TRUE((R.linear() * mo.gravity_world).isApprox(Eigen::Vector3d(0, -1, 0), 1e-6));
  std::cout << "7-Scenes map: " << g.nodes.size() << " nodes, " << g.meshes.size() << " meshes, " << surfaces
            << " surfaces (" << outlines << " outlined, " << triangles << " triangles), " << lines << " lines, "
            << points.points_model_m.size() << " points, " << g.materials.size() << " materials, "
            << fs::file_size(out / "7scenes_map.glb") << " bytes\n";

  Recognizer recognizer(map);
  FrameProcessor proc(rec->calibration(), processing);
  const LocalModel query = proc.process(rec->load(500));
  const RecognitionResult res = recognizer.localize(query);
  ASSERT_FALSE(res.ranked.empty());
  exportLocalizationGltf(map, query, res, 0, out / "7scenes_frame500.gltf", o);
  const tinygltf::Model gl = load(out / "7scenes_frame500.gltf");
  const tinygltf::Node& rl = gl.nodes[size_t(gl.scenes[0].nodes[0])];
  EXPECT_EQ(rl.extras.Get("localisation").Get("known").Get<bool>(), res.known);
  const int q = child(gl, gl.scenes[0].nodes[0], "query");
  ASSERT_GE(q, 0);
  const Eigen::Isometry3d T_map_query =
      map.models[size_t(res.ranked[0].model)].T_map_model * res.ranked[0].T_model_query;
  EXPECT_LT(((nodeTransform(rl) * nodeTransform(gl.nodes[size_t(q)])).matrix() - (R * T_map_query).matrix())
                .cwiseAbs()
                .maxCoeff(),
            1e-6);
  std::cout << "7-Scenes frame 500: " << res.decision << "; " << rl.children.size() - 1 << " local models, "
            << fs::file_size(out / "7scenes_frame500.gltf") << " bytes\n";

  if (const std::string why = validatorMissing(); !why.empty()) {
    std::cout << "validator skipped: " << why << "\n";
    return;
  }
  const ValidatorRun v = runValidator({out / "7scenes_map.glb", out / "7scenes_frame500.gltf"});
  std::cout << v.output;
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_EQ(v.errors, 0);
}

}  // namespace
}  // namespace facet
