#include "ui/map_scene.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>
#include <unordered_map>

#include "core/descriptors/descriptor_spec.h"
#include "core/features/lines.h"
#include "core/features/overlay.h"

namespace facet::ui {

using recognition::LocalModel;
using recognition::Map;
using recognition::ModelLine;
using recognition::ModelSurface;
using render::ColoredVertex;
using render::SceneGeometry;

const char* colorByName(ColorBy c) {
  switch (c) {
    case ColorBy::Segment: return "segment";
    case ColorBy::Normal: return "normal";
    case ColorBy::Descriptor: return "descriptor";
  }
  return "?";
}

namespace {

struct Rgba {
  float r, g, b;
  uint8_t a = 255;
};

const Rgba kAccent{255, 200, 40};
const Rgba kIgnored{135, 138, 145, kIgnoredAlpha};
const Rgba kDimTarget{40, 42, 48};
const Rgba kQueryTint{90, 150, 255, kQueryAlpha};

ColoredVertex vertex(const Eigen::Vector3f& p, const Rgba& c) {
  auto u8 = [](float v) { return uint8_t(std::clamp(v, 0.f, 255.f) + 0.5f); };
  return {p.x(), p.y(), p.z(), u8(c.r), u8(c.g), u8(c.b), c.a};
}

Rgba mix(const Rgba& a, const Rgba& b, float w) {  // w of b
  return {a.r + (b.r - a.r) * w, a.g + (b.g - a.g) * w, a.b + (b.b - a.b) * w, a.a};
}

Rgba scaled(const Rgba& c, float k) { return {c.r * k, c.g * k, c.b * k, c.a}; }

Rgba fromBgr(const cv::Vec3b& bgr) { return {float(bgr[2]), float(bgr[1]), float(bgr[0])}; }

// The hue of the fullest hue cell of a split HSV histogram (HSV<bins>S:
// the first `bins` cells are hue), as a saturated colour; grey otherwise.
Rgba dominantHue(const descriptors::Histogram& h, const descriptors::DescriptorSpec* spec) {
  if (h.empty() || !spec || spec->family != descriptors::Family::kHSV || !spec->split_channels) return {150, 150, 150};
  int best = -1;
  float best_w = 0;
  for (size_t i = 0; i < h.cells.size(); ++i)
    if (int(h.cells[i]) < spec->bins && h.weights[i] > best_w) best = int(h.cells[i]), best_w = h.weights[i];
  if (best < 0) return {150, 150, 150};
  const float hue6 = 6.f * (float(best) + 0.5f) / float(spec->bins);
  const float x = 1.f - std::abs(std::fmod(hue6, 2.f) - 1.f);
  float r = 0, g = 0, b = 0;
  switch (int(hue6) % 6) {
    case 0: r = 1, g = x; break;
    case 1: r = x, g = 1; break;
    case 2: g = 1, b = x; break;
    case 3: g = x, b = 1; break;
    case 4: r = x, b = 1; break;
    default: r = 1, b = x; break;
  }
  return {40 + 190 * r, 40 + 190 * g, 40 + 190 * b};
}

// What every surface and line of one local model is drawn with.
struct Style {
  const MapSceneOptions* options;
  const descriptors::DescriptorSpec* spec;  // the map's descriptor, or nullptr
  Eigen::Vector3f light;                    // unit, scene frame: baked shading
  bool dim = false;                         // another local model is selected
  bool selected = false;                    // this local model is selected: outlined
  bool query = false;                       // hypothesis scenes: the query's features
  int color_offset = 0;                     // added to the surface index for segment colours
};

Rgba surfaceColor(const ModelSurface& s, int index, const Eigen::Vector3f& n_scene, const Style& st, bool picked) {
  if (picked) return kAccent;
  if (s.ignored) return kIgnored;
  Rgba c;
  bool shade = true;
  switch (st.options->color_by) {
    case ColorBy::Segment: c = fromBgr(features::segmentColor(index + st.color_offset)); break;
    case ColorBy::Normal:
      c = {127.5f * (n_scene.x() + 1), 127.5f * (n_scene.y() + 1), 127.5f * (n_scene.z() + 1)};
      shade = false;  // the colour is the direction already
      break;
    case ColorBy::Descriptor:
      c = s.mean_rgb.isZero() ? dominantHue(s.descriptor, st.spec)
                              : Rgba{255 * s.mean_rgb.x(), 255 * s.mean_rgb.y(), 255 * s.mean_rgb.z()};
      break;
  }
  // A fixed light from above: walls, floor and table tops differ in brightness.
  if (shade) c = scaled(c, 0.62f + 0.38f * std::abs(n_scene.dot(st.light)));
  if (st.query) c = mix(c, kQueryTint, 0.55f), c.a = kQueryAlpha;
  if (st.dim) c = mix(c, kDimTarget, 0.45f);
  return c;
}

// Boundary edges of a triangle mesh: the edges used by exactly one triangle.
void boundaryEdges(const std::vector<uint32_t>& tris, std::vector<std::pair<uint32_t, uint32_t>>* edges) {
  std::vector<uint64_t> keys;
  keys.reserve(tris.size());
  for (size_t t = 0; t + 2 < tris.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = tris[t + size_t(k)], b = tris[t + size_t((k + 1) % 3)];
      keys.push_back(uint64_t(std::min(a, b)) << 32 | std::max(a, b));
    }
  std::sort(keys.begin(), keys.end());
  edges->clear();
  for (size_t i = 0; i < keys.size();) {
    size_t j = i + 1;
    while (j < keys.size() && keys[j] == keys[i]) ++j;
    if (j - i == 1) edges->emplace_back(uint32_t(keys[i] >> 32), uint32_t(keys[i] & 0xffffffffu));
    i = j;
  }
}

// Vertex clustering: every vertex moves to the first vertex of its grid
// cell, and triangles left with two equal corners are dropped. Planar
// outlines stay planar; a cell is small beside the surfaces drawn.
void decimate(const std::vector<Eigen::Vector3f>& v, float cell_m, std::vector<uint32_t>* tris) {
  std::unordered_map<uint64_t, uint32_t> first_in_cell;
  first_in_cell.reserve(v.size());
  std::vector<uint32_t> remap(v.size());
  const float inv = 1.f / cell_m;
  for (size_t i = 0; i < v.size(); ++i) {
    uint64_t key = 0;
    for (int k = 0; k < 3; ++k) key = key * 2097152u + (uint64_t(int64_t(std::floor(v[i][k] * inv)) + 1048576) & 2097151u);
    remap[i] = first_in_cell.emplace(key, uint32_t(i)).first->second;
  }
  size_t kept = 0;
  for (size_t t = 0; t + 2 < tris->size(); t += 3) {
    const uint32_t a = remap[(*tris)[t]], b = remap[(*tris)[t + 1]], c = remap[(*tris)[t + 2]];
    if (a == b || b == c || a == c) continue;
    (*tris)[kept++] = a, (*tris)[kept++] = b, (*tris)[kept++] = c;
  }
  tris->resize(kept);
}

void appendSurface(const ModelSurface& s, int index, const Eigen::Isometry3f& T_scene_model, const FeatureRef& ref,
                   const Style& st, SceneGeometry* out, ScenePickIndex* pick) {
  const Eigen::Vector3f n_scene = (T_scene_model.linear() * s.n.cast<float>()).normalized();
  const bool picked = st.options->picked == ref;
  const Rgba fill = surfaceColor(s, index, n_scene, st, picked);
  // The mesh in the scene frame: the outline's triangles, or the extent box.
  std::vector<Eigen::Vector3f> v;
  std::vector<uint32_t> tris;
  const size_t nv = s.outline_m.size();
  bool ok = nv >= 3 && s.outline_triangles.size() >= 3;
  for (uint32_t t : s.outline_triangles) ok = ok && t < nv;
  if (ok) {
    v.reserve(nv);
    for (const Eigen::Vector3f& p : s.outline_m) v.push_back(T_scene_model * p);
    tris.assign(s.outline_triangles.begin(), s.outline_triangles.end() - s.outline_triangles.size() % 3);
    if (st.options->decimate_m > 0) decimate(v, st.options->decimate_m, &tris);
  } else {
    const Eigen::Vector4d& e = s.extent_m;
    if (!(e[1] > e[0] && e[3] > e[2])) return;  // nothing to draw
    const Eigen::Vector3d x = s.R_model_surface.col(0), y = s.R_model_surface.col(1);
    for (int k = 0; k < 4; ++k) {
      const double a = e[k == 1 || k == 2 ? 1 : 0], b = e[k >= 2 ? 3 : 2];
      v.push_back(T_scene_model * (s.centroid_m + a * x + b * y).cast<float>());
    }
    tris = {0, 1, 2, 0, 2, 3};
  }
  const uint32_t first = uint32_t(pick ? pick->triangle_vertices.size() : 0);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
  for (uint32_t t : tris) {
    out->triangles.push_back(vertex(v[t], fill));
    if (pick) pick->triangle_vertices.push_back(v[t]);
    lo = lo.cwiseMin(v[t]), hi = hi.cwiseMax(v[t]);
  }
  if (pick) pick->surfaces.push_back({ref, lo, hi, first, uint32_t(tris.size())});
  if (st.options->edges || picked || st.selected) {
    const Rgba edge = picked        ? Rgba{255, 245, 200}
                      : st.selected ? Rgba{255, 214, 110}
                      : s.ignored   ? Rgba{110, 112, 118}
                                    : scaled(fill, 0.45f);
    std::vector<std::pair<uint32_t, uint32_t>> edges;
    boundaryEdges(tris, &edges);
    for (const auto& [a, b] : edges) {
      out->lines.push_back(vertex(v[a], edge));
      out->lines.push_back(vertex(v[b], edge));
    }
  }
}

void appendLine(const ModelLine& l, const Eigen::Isometry3f& T_scene_model, const FeatureRef& ref, const Style& st,
                SceneGeometry* out, ScenePickIndex* pick) {
  const Eigen::Vector3f p0 = T_scene_model * l.p0_m.cast<float>(), p1 = T_scene_model * l.p1_m.cast<float>();
  Rgba c;
  if (st.options->picked == ref)
    c = kAccent;
  else if (l.ignored)
    c = kIgnored;
  else {
    const cv::Scalar bgr = features::lineColor(features::LineType(std::clamp(l.type, 0, 2)));
    c = {float(bgr[2]), float(bgr[1]), float(bgr[0])};
    if (st.query) c = mix(c, kQueryTint, 0.5f);
    if (st.dim) c = mix(c, kDimTarget, 0.45f);
  }
  c.a = 255;  // GL_LINES are not blended; the grey says "ignored"
  out->lines.push_back(vertex(p0, c));
  out->lines.push_back(vertex(p1, c));
  if (pick) pick->lines.push_back({ref, p0, p1});
}

void appendModel(const LocalModel& m, const Eigen::Isometry3f& T_scene_model, const Style& st, SceneGeometry* out,
                 ScenePickIndex* pick) {
  const MapSceneOptions& o = *st.options;
  if (o.surfaces)
    for (size_t i = 0; i < m.surfaces.size(); ++i)
      appendSurface(m.surfaces[i], int(i), T_scene_model, {FeatureRef::Kind::Surface, m.id, int(i), st.query}, st,
                    out, pick);
  if (o.lines)
    for (size_t i = 0; i < m.lines.size(); ++i)
      appendLine(m.lines[i], T_scene_model, {FeatureRef::Kind::Line, m.id, int(i), st.query}, st, out, pick);
}

std::unique_ptr<descriptors::DescriptorSpec> specOf(const std::string& name) {
  if (name.empty()) return nullptr;
  try {
    return std::make_unique<descriptors::DescriptorSpec>(descriptors::parseDescriptor(name));
  } catch (const std::exception&) {
    return nullptr;  // an unknown name only loses the hue fallback
  }
}

Eigen::Vector3f lightFor(const Eigen::Vector3f& up) {
  // From above and a little to the side, so no common wall is lit edge-on.
  const Eigen::Vector3f side = up.unitOrthogonal();
  return (up + 0.45f * side).normalized();
}

cv::Vec3b rgb(const Rgba& c) { return cv::Vec3b(uint8_t(c.r), uint8_t(c.g), uint8_t(c.b)); }

}  // namespace

Eigen::Vector3f mapUp(const Map& map) {
  Eigen::Vector3f sum_gravity = Eigen::Vector3f::Zero(), sum_camera = Eigen::Vector3f::Zero();
  for (const LocalModel& m : map.models) {
    const Eigen::Matrix3f R = m.T_map_model.linear().cast<float>();
    if (!m.gravity.isZero()) sum_gravity -= R * m.gravity.cast<float>().normalized();
    sum_camera -= R.col(1);
  }
  const Eigen::Vector3f up = sum_gravity.norm() > 1e-3f ? sum_gravity : sum_camera;
  return up.norm() > 1e-3f ? up.normalized() : Eigen::Vector3f(0, -1, 0);
}

void buildMapScene(const Map& map, const MapSceneOptions& options, SceneGeometry* out, ScenePickIndex* index) {
  out->clear();
  if (index) index->clear();
  const auto spec = specOf(map.descriptor);
  Style st{&options, spec.get(), lightFor(mapUp(map))};
  const bool any_selected = map.indexOf(options.selected_model_id) >= 0;
  int color_offset = 0;
  for (const LocalModel& m : map.models) {
    const Eigen::Isometry3f T = m.T_map_model.cast<float>();
    const bool selected = m.id == options.selected_model_id;
    st.dim = any_selected && !selected;
    st.selected = selected;
    // Consecutive local models get different colours for their first surfaces.
    st.color_offset = color_offset;
    color_offset += int(m.surfaces.size());
    appendModel(m, T, st, out, index);
    if (options.frusta)
      render::appendFrustum(map.camera, m.T_map_model, selected ? 1.6f * options.frustum_depth_m : options.frustum_depth_m,
                            selected ? rgb(kAccent) : cv::Vec3b(120, 132, 150), out);
  }
}

void buildHypothesisScene(const LocalModel& model, const LocalModel& query, const recognition::Hypothesis& h,
                          const PinholeIntrinsics& camera, const MapSceneOptions& options, SceneGeometry* out,
                          ScenePickIndex* index) {
  out->clear();
  if (index) index->clear();
  const Eigen::Vector3f up =
      model.gravity.isZero() ? Eigen::Vector3f(0, -1, 0) : Eigen::Vector3f(-model.gravity.cast<float>().normalized());
  Style st{&options, nullptr, lightFor(up)};
  appendModel(model, Eigen::Isometry3f::Identity(), st, out, index);
  st.query = true;
  const Eigen::Isometry3f T_model_query = h.T_model_query.cast<float>();
  appendModel(query, T_model_query, st, out, index);
  if (options.frusta) {
    render::appendFrustum(camera, Eigen::Isometry3d::Identity(), options.frustum_depth_m, cv::Vec3b(120, 132, 150), out);
    render::appendFrustum(camera, h.T_model_query, options.frustum_depth_m, rgb(kQueryTint), out);
  }
  auto link = [&](const Eigen::Vector3f& a, const Eigen::Vector3f& b, float llr) {
    const Rgba c = llr > 0 ? Rgba{80, 230, 120} : Rgba{240, 80, 70};
    out->lines.push_back(vertex(a, c));
    out->lines.push_back(vertex(b, c));
  };
  for (const recognition::FeatureMatch& m : h.surfaces) {
    // A neighbouring local model's surface (model index past this one's) is not in this scene.
    if (m.query < 0 || m.model < 0 || size_t(m.query) >= query.surfaces.size() ||
        size_t(m.model) >= model.surfaces.size())
      continue;
    link(T_model_query * query.surfaces[size_t(m.query)].centroid_m.cast<float>(),
         model.surfaces[size_t(m.model)].centroid_m.cast<float>(), m.llr());
  }
  for (const recognition::FeatureMatch& m : h.lines) {
    if (m.query < 0 || m.model < 0 || size_t(m.query) >= query.lines.size() || size_t(m.model) >= model.lines.size())
      continue;
    const ModelLine &q = query.lines[size_t(m.query)], &l = model.lines[size_t(m.model)];
    link(T_model_query * (0.5 * (q.p0_m + q.p1_m)).cast<float>(), (0.5 * (l.p0_m + l.p1_m)).cast<float>(), m.llr());
  }
}

namespace {

// Slab test: does the ray enter the box before `t_max`?
bool rayHitsBox(const Eigen::Vector3f& o, const Eigen::Vector3f& inv_d, const Eigen::Vector3f& lo,
                const Eigen::Vector3f& hi, float pad, float t_max) {
  float t0 = 0, t1 = t_max;
  for (int k = 0; k < 3; ++k) {
    float a = (lo[k] - pad - o[k]) * inv_d[k], b = (hi[k] + pad - o[k]) * inv_d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a), t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}

// Moeller-Trumbore; returns t > 0 or infinity.
float rayTriangle(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& a,
                  const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const Eigen::Vector3f e1 = b - a, e2 = c - a, p = d.cross(e2);
  const float det = e1.dot(p);
  if (std::abs(det) < 1e-12f) return kInf;
  const float inv = 1.f / det;
  const Eigen::Vector3f s = o - a;
  const float u = s.dot(p) * inv;
  if (u < 0 || u > 1) return kInf;
  const Eigen::Vector3f q = s.cross(e1);
  const float v = d.dot(q) * inv;
  if (v < 0 || u + v > 1) return kInf;
  const float t = e2.dot(q) * inv;
  return t > 0 ? t : kInf;
}

// Closest approach of the ray o + t d (|d| = 1, t >= 0) and the segment
// p0 p1: the ray parameter t there and the distance between the two.
void rayToSegment(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& p0,
                  const Eigen::Vector3f& p1, float* t, float* dist) {
  const Eigen::Vector3f u = p1 - p0, w = o - p0;
  const float uu = u.dot(u), ud = u.dot(d), uw = u.dot(w), dw = d.dot(w);
  const float den = uu - ud * ud;  // |u|^2 |d|^2 - (u.d)^2, d unit
  float s = uu > 0 ? (den > 1e-12f ? (uw - ud * dw) / den : 0.f) : 0.f;  // on the segment, 0..1
  s = std::clamp(s, 0.f, 1.f);
  // Best t for that segment point, then the best segment point for that t.
  float tt = std::max(0.f, (p0 + s * u - o).dot(d));
  if (uu > 0) s = std::clamp((o + tt * d - p0).dot(u) / uu, 0.f, 1.f);
  tt = std::max(0.f, (p0 + s * u - o).dot(d));
  *t = tt;
  *dist = (o + tt * d - (p0 + s * u)).norm();
}

}  // namespace

PickHit pickFeature(const ScenePickIndex& index, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir_in,
                    float tolerance_rad) {
  PickHit best;
  if (!(dir_in.norm() > 0)) return best;
  const Eigen::Vector3f d = dir_in.normalized();
  const Eigen::Vector3f inv_d(1.f / d.x(), 1.f / d.y(), 1.f / d.z());
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (const ScenePickIndex::Surface& s : index.surfaces) {
    if (!rayHitsBox(origin, inv_d, s.box_min, s.box_max, 1e-4f, best.distance_m)) continue;
    const Eigen::Vector3f* v = index.triangle_vertices.data() + s.first;
    for (uint32_t k = 0; k + 2 < s.count; k += 3) {
      const float t = rayTriangle(origin, d, v[k], v[k + 1], v[k + 2]);
      if (t < best.distance_m) best.distance_m = t, best.feature = s.ref;
    }
  }
  // Lines: within the angular tolerance, and not hidden behind the surface
  // hit (a margin, since a line usually lies on a surface's edge).
  const float surface_t = best.distance_m;
  float best_line_score = kInf;
  for (const ScenePickIndex::Line& l : index.lines) {
    float t, dist;
    rayToSegment(origin, d, l.p0, l.p1, &t, &dist);
    if (t <= 0 || dist > tolerance_rad * t) continue;
    if (surface_t < kInf && t > surface_t * 1.03f + 0.02f) continue;
    const float score = dist / t;  // the line nearest the ray in angle
    if (score < best_line_score) {
      best_line_score = score;
      best.feature = l.ref;
      best.distance_m = t;
    }
  }
  return best;
}

render::OrbitView frameMapView(const Map& map, const SceneGeometry& geometry, float fov_y_rad) {
  render::OrbitView view;
  Eigen::Vector3f center;
  float radius;
  geometry.bounds(&center, &radius);
  // A fifth of the way towards the cameras: their frusta stay in view too.
  Eigen::Vector3f cameras = Eigen::Vector3f::Zero();
  for (const LocalModel& m : map.models) cameras += m.T_map_model.translation().cast<float>();
  if (!map.models.empty()) center += 0.2f * (cameras / float(map.models.size()) - center);
  view.target = center;
  view.up = mapUp(map);
  // Front: back along the cameras' mean viewing direction, so the default
  // view looks the way the map was recorded, from above their shoulders.
  Eigen::Vector3f looking = Eigen::Vector3f::Zero();
  for (const LocalModel& m : map.models) looking += m.T_map_model.linear().cast<float>().col(2);
  looking -= looking.dot(view.up) * view.up;
  view.front = looking.norm() > 1e-3f ? Eigen::Vector3f(-looking.normalized()) : view.up.unitOrthogonal();
  view.yaw_rad = 0.f;
  view.pitch_rad = 0.6f;  // ~35 degrees above the horizon
  view.distance_m = 0.95f * std::max(0.5f, radius) / std::tan(fov_y_rad / 2);
  return view;
}

void viewRay(const render::ViewCamera& camera, float x_px, float y_px, int width_px, int height_px,
             Eigen::Vector3f* origin, Eigen::Vector3f* dir) {
  const float aspect = float(width_px) / float(std::max(1, height_px));
  const float tan_half = std::tan(camera.fov_y_rad / 2);
  const float nx = 2.f * x_px / float(std::max(1, width_px)) - 1.f;
  const float ny = 1.f - 2.f * y_px / float(std::max(1, height_px));
  const Eigen::Vector3f d_view(nx * tan_half * aspect, ny * tan_half, -1.f);  // GL view: looking down -z
  *origin = camera.T_world_view.translation();
  *dir = (camera.T_world_view.linear() * d_view).normalized();
}

}  // namespace facet::ui
