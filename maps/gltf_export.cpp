#include "maps/gltf_export.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>

#include "core/error.h"
#include "core/features/lines.h"
#include "maps/gltf_builder.h"

namespace facet {

namespace {

using namespace gltf_detail;
using recognition::LocalModel;
using recognition::Map;
using recognition::ModelLine;
using recognition::ModelSurface;
using Value = tinygltf::Value;
using Isometries = std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>;

// ------------------------------------------------------------ colours

// Distinct colours: hues a golden angle apart, so neighbours in the
// informativeness order (often neighbours in the image) differ most.
Eigen::Vector3f segmentColour(size_t i) {
  const float h = std::fmod(0.08f + 0.61803398875f * float(i), 1.0f) * 6;
  const float s = i % 2 ? 0.55f : 0.75f, v = i % 3 == 2 ? 0.8f : 0.95f;
  const float c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0f) - 1)), m = v - c;
  Eigen::Vector3f rgb;
  switch (int(h)) {
    case 0: rgb = {c, x, 0}; break;
    case 1: rgb = {x, c, 0}; break;
    case 2: rgb = {0, c, x}; break;
    case 3: rgb = {0, x, c}; break;
    case 4: rgb = {x, 0, c}; break;
    default: rgb = {c, 0, x}; break;
  }
  return rgb + Eigen::Vector3f::Constant(m);
}

Look lookOf(Eigen::Vector3f srgb, float alpha, bool unlit) {
  Look l;
  l.srgb = srgb, l.alpha = alpha, l.unlit = unlit;
  return l;
}

const Look kIgnored = lookOf({0.55f, 0.55f, 0.55f}, 0.35f, false);
const Look kIgnoredLine = lookOf({0.55f, 0.55f, 0.55f}, 1, true);
const Look kQuerySurface = lookOf({1.0f, 0.55f, 0.1f}, 0.55f, false);
const Look kQueryLine = lookOf({0.95f, 0.2f, 0.9f}, 1, true);
const Look kQueryFrustum = lookOf({1.0f, 0.55f, 0.1f}, 1, true);
const Look kFrustum = lookOf({0.25f, 0.6f, 1.0f}, 1, true);
const Look kSurfaceMatch = lookOf({1.0f, 0.95f, 0.1f}, 1, true);
const Look kLineMatch = lookOf({0.1f, 0.95f, 0.95f}, 1, true);

Look lineLook(int type) {
  switch (features::LineType(type)) {
    case features::LineType::kOccluding: return lookOf({0.9f, 0.2f, 0.2f}, 1, true);
    case features::LineType::kIntersection: return lookOf({0.2f, 0.8f, 0.3f}, 1, true);
    case features::LineType::kColour: return lookOf({0.25f, 0.45f, 1.0f}, 1, true);
  }
  return lookOf({0.8f, 0.8f, 0.8f}, 1, true);
}

std::string lineTypeName(int type) {
  return type >= 0 && type <= 2 ? features::toString(features::LineType(type)) : "type " + std::to_string(type);
}

// ------------------------------------------------------------ nodes and extras

tinygltf::Node namedNode(const std::string& name) {
  tinygltf::Node n;
  n.name = name;
  return n;
}

// glTF node TRS from a rigid transform (no scale); the quaternion is
// normalised, as the validator requires unit rotations.
void setPose(tinygltf::Node* node, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(T.linear()).normalized();
  const Eigen::Vector3d t = T.translation();
  if (!t.isZero(0)) node->translation = {t.x(), t.y(), t.z()};
  if (!q.coeffs().isApprox(Eigen::Quaterniond::Identity().coeffs(), 0))
    node->rotation = {q.x(), q.y(), q.z(), q.w()};
}

Value vec3(const Eigen::Vector3d& v) { return jVec(v.data(), 3); }

Value rowMajor(const Eigen::Matrix4d& M) {
  const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> R = M;
  return jVec(R.data(), 16);
}

Value::Object& objectOf(Value* v) {
  if (!v->IsObject()) *v = Value(Value::Object{});
  return v->Get<Value::Object>();
}

// ------------------------------------------------------------ surfaces

struct Triangles {
  Points3f p;
  std::vector<uint32_t> idx;
};

// Keeps only valid, non-degenerate triangles, wound counter-clockwise about
// the normal (glTF's front face), over the vertices they use.
Triangles cleanTriangles(const Points3f& v, const std::vector<uint32_t>& tri, const Eigen::Vector3f& n) {
  Triangles out;
  std::vector<int64_t> remap(v.size(), -1);
  auto use = [&](uint32_t i) {
    if (remap[i] < 0) remap[i] = int64_t(out.p.size()), out.p.push_back(v[i]);
    return uint32_t(remap[i]);
  };
  for (size_t k = 0; k + 2 < tri.size(); k += 3) {
    uint32_t a = tri[k], b = tri[k + 1], c = tri[k + 2];
    if (a >= v.size() || b >= v.size() || c >= v.size() || a == b || b == c || a == c) continue;
    if (!v[a].allFinite() || !v[b].allFinite() || !v[c].allFinite()) continue;
    const Eigen::Vector3f cross = (v[b] - v[a]).cross(v[c] - v[a]);
    if (cross.norm() < 1e-10f) continue;  // 2 area < 1e-10 m^2: nothing to see
    if (cross.dot(n) < 0) std::swap(b, c);
    out.idx.insert(out.idx.end(), {use(a), use(b), use(c)});
  }
  return out;
}

// The outline's triangles, or (maps saved before outlines) the extent
// rectangle in S_F about the centroid.
Triangles surfaceTriangles(const ModelSurface& s, bool* from_outline) {
  const Eigen::Vector3f n = s.n.cast<float>();
  *from_outline = !s.outline_triangles.empty() && !s.outline_m.empty();
  if (*from_outline) return cleanTriangles(s.outline_m, s.outline_triangles, n);
  const Eigen::Vector4d& e = s.extent_m;
  Points3f quad;
  for (const auto& xy : {Eigen::Vector2d(e[0], e[2]), Eigen::Vector2d(e[1], e[2]), Eigen::Vector2d(e[1], e[3]),
                         Eigen::Vector2d(e[0], e[3])})
    quad.push_back((s.centroid_m + s.R_model_surface * Eigen::Vector3d(xy.x(), xy.y(), 0)).cast<float>());
  return cleanTriangles(quad, {0, 1, 2, 0, 2, 3}, n);
}

Value surfaceExtras(const ModelSurface& s, size_t index, bool from_outline) {
  Value::Object o;
  o["index"] = jInt(int64_t(index));
  o["n"] = vec3(s.n);
  o["rho_m"] = jNum(s.rho_m);
  o["centroid_m"] = vec3(s.centroid_m);
  o["area_m2"] = jNum(s.area_m2);
  o["pixel_count"] = jInt(s.pixel_count);
  if (!s.label.empty()) o["label"] = jStr(s.label);
  o["ignored"] = jBool(s.ignored);
  o["geometry"] = jStr(from_outline ? "outline" : "extent");
  if (!s.mean_rgb.isZero()) o["mean_rgb"] = vec3(s.mean_rgb.cast<double>());
  return Value(std::move(o));
}

void addSurfaces(GltfBuilder& b, const LocalModel& m, const GltfExportOptions& opt, bool query, int parent) {
  const int group = b.addNode(namedNode("surfaces"), parent);
  for (size_t i = 0; i < m.surfaces.size(); ++i) {
    const ModelSurface& s = m.surfaces[i];
    if (s.ignored && opt.skip_ignored) continue;
    bool from_outline = false;
    const Triangles t = surfaceTriangles(s, &from_outline);
    tinygltf::Node node = namedNode("surface " + std::to_string(i) + (s.label.empty() ? "" : " " + s.label));
    node.extras = surfaceExtras(s, i, from_outline);
    if (!t.idx.empty()) {
      Look look;
      if (query)
        look = kQuerySurface;
      else if (s.ignored)
        look = kIgnored;
      else if (opt.surface_colour == GltfExportOptions::SurfaceColour::kMean && !s.mean_rgb.isZero())
        look = lookOf(s.mean_rgb.cwiseMax(0).cwiseMin(1), 1, false);
      else
        look = lookOf(segmentColour(i), 1, false);
      GltfBuilder::Prim p;
      p.mode = TINYGLTF_MODE_TRIANGLES;
      p.position = b.positions(t.p);
      p.normal = b.normals(Points3f(t.p.size(), s.n.cast<float>()));
      p.indices = b.indices(t.idx);
      p.material = b.material(look);
      node.mesh = b.mesh(node.name, {p});
    }
    b.addNode(std::move(node), group);
  }
}

// ------------------------------------------------------------ lines, frusta, points

void addLines(GltfBuilder& b, const LocalModel& m, const GltfExportOptions& opt, bool query, int parent) {
  // One primitive per (type, ignored): a viewer shows each type in its colour.
  std::map<std::pair<int, bool>, std::vector<size_t>> groups;
  for (size_t i = 0; i < m.lines.size(); ++i) {
    const ModelLine& l = m.lines[i];
    if ((l.ignored && opt.skip_ignored) || !l.p0_m.allFinite() || !l.p1_m.allFinite()) continue;
    groups[{l.type, l.ignored}].push_back(i);
  }
  if (groups.empty()) return;
  std::vector<GltfBuilder::Prim> prims;
  for (const auto& [key, members] : groups) {
    Points3f p;
    std::vector<int> indices;
    Value::Object labels;
    for (size_t i : members) {
      p.push_back(m.lines[i].p0_m.cast<float>());
      p.push_back(m.lines[i].p1_m.cast<float>());
      indices.push_back(int(i));
      if (!m.lines[i].label.empty()) labels[std::to_string(i)] = jStr(m.lines[i].label);
    }
    Value::Object extras;
    extras["type"] = jStr(lineTypeName(key.first));
    extras["ignored"] = jBool(key.second);
    extras["indices"] = jInts(indices);
    if (!labels.empty()) extras["labels"] = Value(std::move(labels));
    GltfBuilder::Prim prim;
    prim.mode = TINYGLTF_MODE_LINE;
    prim.position = b.positions(p);
    prim.material = b.material(query ? kQueryLine : key.second ? kIgnoredLine : lineLook(key.first));
    prim.extras = Value(std::move(extras));
    prims.push_back(std::move(prim));
  }
  tinygltf::Node node = namedNode("lines");
  node.mesh = b.mesh("lines", std::move(prims));
  b.addNode(std::move(node), parent);
}

// A pyramid from the camera centre to the image corners at depth_m, with a
// small roof over the top edge so that the image's up is visible.
void addFrusta(GltfBuilder& b, const Isometries& T_model_source, const std::vector<std::string>& names,
               const PinholeIntrinsics& cam, double depth_m, const Look& look, int parent) {
  const double u0 = -0.5, u1 = cam.width - 0.5, v0 = -0.5, v1 = cam.height - 0.5;  // image edges (pixel centres at integers)
  // Returns a Vector3d, not an Eigen expression that would outlive its operands.
  auto ray = [&](double u, double v) -> Eigen::Vector3d {
    return Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1) * depth_m;
  };
  const Eigen::Vector3d top_mid = ray(0.5 * (u0 + u1), v0);
  const Eigen::Vector3d local[6] = {Eigen::Vector3d::Zero(), ray(u0, v0), ray(u1, v0), ray(u1, v1), ray(u0, v1),
                                    top_mid - Eigen::Vector3d(0, 0.3 * (ray(u0, v1).y() - top_mid.y()), 0)};
  static const uint32_t kEdges[] = {0, 1, 0, 2, 0, 3, 0, 4, 1, 2, 2, 3, 3, 4, 4, 1, 1, 5, 5, 2};
  Points3f p;
  std::vector<uint32_t> idx;
  for (const auto& T : T_model_source) {
    const uint32_t base = uint32_t(p.size());
    for (const auto& q : local) p.push_back((T * q).cast<float>());
    for (uint32_t e : kEdges) idx.push_back(base + e);
  }
  if (p.empty()) return;
  Value::Object extras;
  extras["source_frames"] = jStrings(names);
  extras["depth_m"] = jNum(depth_m);
  GltfBuilder::Prim prim;
  prim.mode = TINYGLTF_MODE_LINE;
  prim.position = b.positions(p);
  prim.indices = b.indices(idx);
  prim.material = b.material(look);
  prim.extras = Value(std::move(extras));
  tinygltf::Node node = namedNode("frusta");
  node.mesh = b.mesh("frusta", {prim});
  b.addNode(std::move(node), parent);
}

void addPoints(GltfBuilder& b, const ColouredPoints& cloud, const std::filesystem::path& out, int parent) {
  const bool coloured = !cloud.rgb.empty();
  if (coloured && cloud.rgb.size() != cloud.points_model_m.size())
    throw InputError(out, "the point cloud of local model " + std::to_string(cloud.model_id) + " has " +
                              std::to_string(cloud.points_model_m.size()) + " points but " +
                              std::to_string(cloud.rgb.size()) + " colours");
  Points3f p;
  std::vector<Rgb8> rgb;
  for (size_t i = 0; i < cloud.points_model_m.size(); ++i) {
    if (!cloud.points_model_m[i].allFinite()) continue;
    p.push_back(cloud.points_model_m[i]);
    if (coloured) rgb.push_back(cloud.rgb[i]);
  }
  if (p.empty()) return;
  GltfBuilder::Prim prim;
  prim.mode = TINYGLTF_MODE_POINTS;
  prim.position = b.positions(p);
  if (coloured) prim.colour = b.colours(rgb);
  // COLOR_0 multiplies the base colour: white keeps the points' own.
  prim.material = b.material(lookOf(Eigen::Vector3f::Constant(coloured ? 1.0f : 0.63f), 1, true));
  tinygltf::Node node = namedNode("points");
  node.mesh = b.mesh("points", {prim});
  b.addNode(std::move(node), parent);
}

// ------------------------------------------------------------ models and the root

Value modelExtras(const LocalModel& m) {
  Value::Object o;
  o["id"] = jInt(m.id);
  o["name"] = jStr(m.name);
  o["tags"] = jStrings(m.tags);
  if (!m.notes.empty()) o["notes"] = jStr(m.notes);
  if (!m.edited_utc.empty()) o["edited_utc"] = jStr(m.edited_utc);
  if (!m.gravity.isZero()) o["gravity"] = vec3(m.gravity);
  o["source_frames"] = jStrings(m.source_frames);
  o["surface_count"] = jInt(int64_t(m.surfaces.size()));
  o["line_count"] = jInt(int64_t(m.lines.size()));
  return Value(std::move(o));
}

// The local model's features under a new node at T_parent_model.
int addFeatures(GltfBuilder& b, const LocalModel& m, const std::string& name, const Eigen::Isometry3d& T_parent_model,
                const PinholeIntrinsics& cam, const GltfExportOptions& opt, bool query, const ColouredPoints* cloud,
                const std::filesystem::path& out, int parent) {
  tinygltf::Node node = namedNode(name);
  setPose(&node, T_parent_model);
  node.extras = modelExtras(m);
  const int n = b.addNode(std::move(node), parent);
  addSurfaces(b, m, opt, query, n);
  if (opt.lines) addLines(b, m, opt, query, n);
  if (opt.frusta) {
    Isometries T = m.T_model_source;
    if (T.empty()) T.push_back(Eigen::Isometry3d::Identity());  // at least the reference image
    std::vector<std::string> names = m.source_frames;
    if (names.empty()) names.push_back(m.name);
    addFrusta(b, T, names, cam, opt.frustum_depth_m, query ? kQueryFrustum : kFrustum, n);
  }
  if (cloud) addPoints(b, *cloud, out, n);
  return n;
}

std::string modelNodeName(const LocalModel& m) { return m.name.empty() ? "model " + std::to_string(m.id) : m.name; }

int addRoot(GltfBuilder& b, const Map& map) {
  const Eigen::Matrix3d R = gltfFromMapRotation(map);
  bool gravity = false;
  for (const auto& m : map.models) gravity = gravity || !m.gravity.isZero();
  tinygltf::Node root = namedNode("map");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  setPose(&root, T);
  Value::Object o;
  o["source"] = jStr(map.source);
  o["descriptor"] = jStr(map.descriptor);
  Value::Object cam;
  cam["width"] = jInt(map.camera.width), cam["height"] = jInt(map.camera.height);
  cam["fx"] = jNum(map.camera.fx), cam["fy"] = jNum(map.camera.fy);
  cam["cx"] = jNum(map.camera.cx), cam["cy"] = jNum(map.camera.cy);
  o["camera"] = Value(std::move(cam));
  o["poses_known"] = jBool(map.poses_known);
  o["frame_rule"] = jStr(gravity ? "gravity" : "first camera");
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rr = R;
  o["R_gltf_map"] = jVec(Rr.data(), 9);
  o["model_count"] = jInt(int64_t(map.models.size()));
  root.extras = Value(std::move(o));
  return b.addNode(std::move(root), -1);
}

bool wantsBinary(const std::filesystem::path& out, const GltfExportOptions& opt) {
  std::string ext = out.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return opt.binary || ext == ".glb";
}

// ------------------------------------------------------------ matches

Eigen::Vector3d lineMid(const ModelLine& l) { return 0.5 * (l.p0_m + l.p1_m); }

// Matched pairs of hypothesis h as segments in the model's frame.
void addMatches(GltfBuilder& b, const Map& map, const LocalModel& model, const LocalModel& query,
                const recognition::Hypothesis& h, int parent) {
  std::vector<GltfBuilder::Prim> prims;
  auto add = [&](const Points3f& p, Value::Array pairs, const Look& look, const char* kind) {
    if (p.empty()) return;
    Value::Object extras;
    extras["kind"] = jStr(kind);
    extras["pairs"] = Value(std::move(pairs));
    GltfBuilder::Prim prim;
    prim.mode = TINYGLTF_MODE_LINE;
    prim.position = b.positions(p);
    prim.material = b.material(look);
    prim.extras = Value(std::move(extras));
    prims.push_back(std::move(prim));
  };
  Points3f p;
  Value::Array pairs;
  for (const auto& fm : h.surfaces) {
    if (fm.query < 0 || size_t(fm.query) >= query.surfaces.size() || fm.model < 0) continue;
    Eigen::Vector3d c_model;
    Value::Object pair;
    if (size_t(fm.model) < model.surfaces.size()) {
      c_model = model.surfaces[size_t(fm.model)].centroid_m;
    } else if (fm.neighbour_model >= 0 && size_t(fm.neighbour_model) < map.models.size() &&
               fm.neighbour_surface >= 0 &&
               size_t(fm.neighbour_surface) < map.models[size_t(fm.neighbour_model)].surfaces.size()) {
      const LocalModel& nb = map.models[size_t(fm.neighbour_model)];
      c_model = model.T_map_model.inverse() * nb.T_map_model * nb.surfaces[size_t(fm.neighbour_surface)].centroid_m;
      pair["neighbour_model_id"] = jInt(nb.id);
      pair["neighbour_surface"] = jInt(fm.neighbour_surface);
    } else {
      continue;
    }
    p.push_back(c_model.cast<float>());
    p.push_back((h.T_model_query * query.surfaces[size_t(fm.query)].centroid_m).cast<float>());
    pair["query"] = jInt(fm.query), pair["model"] = jInt(fm.model), pair["llr"] = jNum(fm.llr());
    pairs.push_back(Value(std::move(pair)));
  }
  add(p, std::move(pairs), kSurfaceMatch, "surfaces");
  p.clear(), pairs.clear();
  for (const auto& fm : h.lines) {
    if (fm.query < 0 || size_t(fm.query) >= query.lines.size() || fm.model < 0 ||
        size_t(fm.model) >= model.lines.size())
      continue;
    p.push_back(lineMid(model.lines[size_t(fm.model)]).cast<float>());
    p.push_back((h.T_model_query * lineMid(query.lines[size_t(fm.query)])).cast<float>());
    Value::Object pair;
    pair["query"] = jInt(fm.query), pair["model"] = jInt(fm.model), pair["llr"] = jNum(fm.llr());
    pairs.push_back(Value(std::move(pair)));
  }
  add(p, std::move(pairs), kLineMatch, "lines");
  if (prims.empty()) return;
  tinygltf::Node node = namedNode("matches");
  node.mesh = b.mesh("matches", std::move(prims));
  b.addNode(std::move(node), parent);
}

}  // namespace

// ------------------------------------------------------------ public

Eigen::Matrix3d gltfFromMapRotation(const Map& map) {
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();  // camera (y down, z forward) -> glTF
  if (map.models.empty()) return flip;
  const Eigen::Matrix3d R_map_first = map.models.front().T_map_model.linear();
  for (const auto& m : map.models) {
    if (m.gravity.isZero()) continue;
    const Eigen::Vector3d up = -(m.T_map_model.linear() * m.gravity).normalized();
    // The first camera's optical axis made horizontal; its x axis when it
    // looks (nearly) straight up or down.
    Eigen::Vector3d f = R_map_first.col(2) - up * up.dot(R_map_first.col(2));
    if (f.norm() < 1e-3) f = R_map_first.col(0) - up * up.dot(R_map_first.col(0));
    f.normalize();
    Eigen::Matrix3d R;  // rows: glTF's x (right), y (up), z (towards the viewer) in the map frame
    R.row(0) = f.cross(up);
    R.row(1) = up;
    R.row(2) = -f;
    return R;
  }
  return flip * R_map_first.transpose();
}

void exportMapGltf(const Map& map, const std::filesystem::path& out, const GltfExportOptions& options,
                   const std::vector<ColouredPoints>& clouds) {
  for (const auto& c : clouds)
    if (map.indexOf(c.model_id) < 0)
      throw InputError(out, "a point cloud names local model " + std::to_string(c.model_id) +
                                ", which the map does not have");
  GltfBuilder b;
  const int root = addRoot(b, map);
  for (const auto& m : map.models) {
    const ColouredPoints* cloud = nullptr;
    for (const auto& c : clouds)
      if (c.model_id == m.id) cloud = &c;
    addFeatures(b, m, modelNodeName(m), m.T_map_model, map.camera, options, false, cloud, out, root);
  }
  b.write(out, wantsBinary(out, options));
}

void exportLocalizationGltf(const Map& map, const LocalModel& query, const recognition::RecognitionResult& result,
                            size_t rank, const std::filesystem::path& out, const GltfExportOptions& options,
                            const ColouredPoints* query_cloud) {
  if (rank >= result.ranked.size())
    throw InputError(out, "hypothesis rank " + std::to_string(rank) + " asked for, but the result has " +
                              std::to_string(result.ranked.size()) + " hypotheses");
  const recognition::Hypothesis& h = result.ranked[rank];
  if (h.model < 0 || size_t(h.model) >= map.models.size())
    throw InputError(out, "the hypothesis names local model index " + std::to_string(h.model) + " of a map with " +
                              std::to_string(map.models.size()) + " local models (another map's result?)");
  const LocalModel& model = map.models[size_t(h.model)];
  GltfBuilder b;
  const int root = addRoot(b, map);
  {
    Value::Object loc;
    loc["known"] = jBool(result.known);
    loc["decision"] = jStr(result.decision);
    loc["score"] = jNum(result.score);
    loc["posterior"] = jNum(result.posterior);
    loc["rank"] = jInt(int64_t(rank));
    loc["hypotheses"] = jInt(int64_t(result.ranked.size()));
    loc["generated"] = jInt(result.generated);
    loc["candidates"] = jInt(result.candidates);
    objectOf(&b.node(root).extras)["localisation"] = Value(std::move(loc));
  }
  const int model_node = addFeatures(b, model, modelNodeName(model), model.T_map_model, map.camera, options, false,
                                     nullptr, out, root);
  // The neighbouring local models whose surfaces the hypothesis matched.
  std::set<int> neighbours;
  for (const auto& fm : h.surfaces)
    if (fm.neighbour_model >= 0 && fm.neighbour_model != h.model && size_t(fm.neighbour_model) < map.models.size())
      neighbours.insert(fm.neighbour_model);
  for (int k : neighbours) {
    const LocalModel& nb = map.models[size_t(k)];
    addFeatures(b, nb, modelNodeName(nb), nb.T_map_model, map.camera, options, false, nullptr, out, root);
  }
  addMatches(b, map, model, query, h, model_node);

  const Eigen::Isometry3d T_map_query = model.T_map_model * h.T_model_query;
  const int q = addFeatures(b, query, "query", T_map_query, map.camera, options, true, query_cloud, out, root);
  Value::Object& qx = objectOf(&b.node(q).extras);
  qx.erase("id");  // a query has no map id; 0 would read as local model 0
  qx["role"] = jStr("query");
  qx["model_id"] = jInt(model.id);
  qx["model_name"] = jStr(model.name);
  qx["score"] = jNum(h.score);
  qx["posterior"] = jNum(h.posterior);
  qx["refined"] = jBool(h.refined);
  qx["free_space_llr"] = jNum(h.free_space_llr);
  qx["contradicted"] = jInts(h.contradicted);
  qx["T_model_query"] = rowMajor(h.T_model_query.matrix());
  b.write(out, wantsBinary(out, options));
}

}  // namespace facet
