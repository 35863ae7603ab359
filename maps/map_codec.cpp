// One local model's bytes (FACETMAP v1 and v2 records, the map database's
// features blob) and the value checks every writer and reader applies
// (checkMap, checkLocalModel). The file framing is in map_file.cpp.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/descriptors/descriptor_spec.h"
#include "core/error.h"
#include "core/features/lines.h"
#include "maps/map_file.h"
#include "maps/map_file_format.h"

namespace facet::maps {

using recognition::LocalModel;
using recognition::Map;
using recognition::ModelLine;
using recognition::ModelSurface;

namespace {

namespace fmt = format;

// Normals and directions are normalised in double; 1e-3 catches a wrong
// value, not rounding. Poses are orthonormalised when loaded and then only
// composed, so their drift stays far below 1e-6.
constexpr double kUnitTolerance = 1e-3;
constexpr double kRigidTolerance = 1e-6;
// features::LineType's values are 0 .. kColour; a new type appended there is
// accepted here after a rebuild.
constexpr int kLineTypeCount = int(features::LineType::kColour) + 1;

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

bool fitsU32(size_t n) { return n <= std::numeric_limits<uint32_t>::max(); }

// nullptr when T is a rigid transform with finite entries.
const char* poseProblem(const Eigen::Isometry3d& T) {
  if (!T.matrix().allFinite()) return "is not finite";
  if (T.matrix().row(3) != Eigen::RowVector4d(0, 0, 0, 1)) return "has a bottom row other than 0 0 0 1";
  const Eigen::Matrix3d R = T.linear();
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  // Written so that a NaN (huge entries overflowing) fails too.
  if (!(off <= kRigidTolerance && R.determinant() > 0))
    return "is not rigid (its rotation is not a rotation)";
  return nullptr;
}

bool unit(const Eigen::Vector3d& v) { return v.allFinite() && std::abs(v.norm() - 1) <= kUnitTolerance; }

// "2026-12-18T14:20:00Z": what the editor writes (to the second, UTC).
bool isoUtc(const std::string& t) {
  static const char kShape[] = "dddd-dd-ddTdd:dd:ddZ";
  if (t.size() != sizeof kShape - 1) return false;
  for (size_t i = 0; i < t.size(); ++i)
    if (kShape[i] == 'd' ? !std::isdigit(static_cast<unsigned char>(t[i])) : t[i] != kShape[i]) return false;
  return true;
}

class Checker {
 public:
  Checker(const std::string& name, const std::string& prefix) : name_(name), prefix_(prefix) {}

  void map(const Map& map) {
    try {
      map.camera.check("");
    } catch (const InputError& e) {
      bad("the camera", e.problem());
    }
    setDescriptor(map.descriptor);
    std::set<std::string> seen;
    for (const auto& [param, value] : map.params) {
      if (param.empty()) bad("the parameters", "a parameter has no name");
      if (!std::isfinite(value)) bad("parameter " + param, "value " + num(value) + " is not finite");
      if (!seen.insert(param).second) bad("parameter " + param, "appears twice");
    }
    for (const std::string* s : {&map.descriptor, &map.source})
      if (!fitsU32(s->size())) bad("the map", "a string is longer than 4 GiB");
    if (!fitsU32(map.params.size()) || !fitsU32(map.models.size()))
      bad("the map", "more than 2^32 parameters or local models");
    std::set<int> ids;
    for (size_t m = 0; m < map.models.size(); ++m) {
      const std::string where = "local model " + std::to_string(m);
      model(map.models[m], where);
      if (!ids.insert(map.models[m].id).second)
        bad(where, "id " + std::to_string(map.models[m].id) + " appears twice (ids are unique)");
    }
  }

  void setDescriptor(const std::string& descriptor) {
    descriptor_cells_ = 0;
    if (descriptor.empty()) return;
    try {
      descriptor_cells_ = descriptors::parseDescriptor(descriptor).cells();
    } catch (const std::invalid_argument& e) {
      // One line: the parser's message ends with the whole grammar.
      std::string why = e.what();
      why = why.substr(0, std::min(why.find(". Valid forms"), why.find('\n')));
      throw InputError(name_, prefix_ + why + " (not a descriptor this Facet knows)");
    }
  }

  void model(const LocalModel& lm, const std::string& where) {
    const auto at = [&](const char* kind, size_t k) { return where + " " + kind + " " + std::to_string(k); };
    if (lm.id < 0) bad(where, "id " + std::to_string(lm.id) + " is negative");
    if (const char* p = poseProblem(lm.T_map_model)) bad(where, std::string("T_map_model ") + p);
    if (lm.source_frames.size() != lm.T_model_source.size())
      bad(where, std::to_string(lm.source_frames.size()) + " source frames but " +
                     std::to_string(lm.T_model_source.size()) + " source poses");
    if (!lm.gravity.allFinite() || (!lm.gravity.isZero() && std::abs(lm.gravity.norm() - 1) > 1e-3))
      bad(where, "gravity is neither a unit vector nor zero (unknown)");
    for (size_t s = 0; s < lm.T_model_source.size(); ++s)
      if (const char* p = poseProblem(lm.T_model_source[s])) bad(at("source", s), std::string("pose ") + p);
    const auto longString = [](const std::string& f) { return !fitsU32(f.size()); };
    if (!fitsU32(lm.name.size()) || !fitsU32(lm.notes.size()) || !fitsU32(lm.source_frames.size()) ||
        !fitsU32(lm.surfaces.size()) || !fitsU32(lm.lines.size()) || !fitsU32(lm.tags.size()) ||
        !fitsU32(lm.thumbnail_jpeg.size()) ||
        std::any_of(lm.source_frames.begin(), lm.source_frames.end(), longString) ||
        std::any_of(lm.tags.begin(), lm.tags.end(), longString))
      bad(where, "a string or list is too long for the format (4 GiB / 2^32 entries)");
    std::set<std::string> tags;
    for (const std::string& tag : lm.tags) {
      if (tag.empty()) bad(where, "a tag is empty");
      if (!tags.insert(tag).second) bad(where, "tag \"" + tag + "\" appears twice");
    }
    if (!lm.edited_utc.empty() && !isoUtc(lm.edited_utc))
      bad(where, "edit time \"" + lm.edited_utc + "\" is not of the form 2026-12-18T14:20:00Z (UTC)");
    // A JPEG opens with the SOI marker and the next marker's FF.
    const auto& j = lm.thumbnail_jpeg;
    if (!j.empty() && (j.size() < 3 || j[0] != 0xFF || j[1] != 0xD8 || j[2] != 0xFF))
      bad(where, "the thumbnail is not a JPEG image (no FF D8 FF start)");
    for (size_t k = 0; k < lm.surfaces.size(); ++k) surface(lm.surfaces[k], at("surface", k));
    for (size_t k = 0; k < lm.lines.size(); ++k) line(lm.lines[k], at("line", k));
  }

  [[noreturn]] void bad(const std::string& where, const std::string& problem) const {
    throw InputError(name_, prefix_ + where + ": " + problem);
  }

 private:
  void surface(const ModelSurface& s, const std::string& where) {
    if (!unit(s.n))
      bad(where, "normal (" + num(s.n.x()) + ", " + num(s.n.y()) + ", " + num(s.n.z()) +
                     ") is not a finite unit vector");
    if (!(std::isfinite(s.rho_m) && s.centroid_m.allFinite() && s.R_model_surface.allFinite() &&
          s.cov_s1_s2_rho.allFinite() && s.extent_m.allFinite() && std::isfinite(s.informativeness)))
      bad(where,
          "holds a value that is not finite (rho, centroid, frame, covariance, extent or "
          "informativeness)");
    if (s.pixel_count < 0) bad(where, "pixel count " + std::to_string(s.pixel_count) + " is negative");
    if (!(std::isfinite(s.area_m2) && s.area_m2 >= 0)) bad(where, "area " + num(s.area_m2) + " m^2 is invalid");
    const descriptors::Histogram& h = s.descriptor;
    if (h.cells.size() != h.weights.size())
      bad(where, "histogram has " + std::to_string(h.cells.size()) + " cells but " +
                     std::to_string(h.weights.size()) + " weights");
    if (!fitsU32(h.cells.size()) || !fitsU32(s.samples_m.size()) || !fitsU32(s.outline_m.size()) ||
        !fitsU32(s.outline_triangles.size()) || !fitsU32(s.label.size()))
      bad(where, "a list or string is too long for the format (2^32 entries)");
    if (h.samples < 0) bad(where, "histogram sample count " + std::to_string(h.samples) + " is negative");
    for (const Eigen::Vector3f& p : s.samples_m)
      if (!p.allFinite()) bad(where, "a free-space sample is not finite");
    if (!h.cells.empty() && descriptor_cells_ == 0) bad(where, "has a histogram but the map names no descriptor");
    for (size_t i = 0; i < h.cells.size(); ++i) {
      if (i > 0 && h.cells[i] <= h.cells[i - 1])
        bad(where, "histogram cells are not strictly increasing (entry " + std::to_string(i) + ")");
      if (h.cells[i] >= uint32_t(descriptor_cells_))
        bad(where, "histogram cell " + std::to_string(h.cells[i]) + " is outside the descriptor's " +
                       std::to_string(descriptor_cells_) + " cells");
      if (!(std::isfinite(h.weights[i]) && h.weights[i] >= 0))
        bad(where, "histogram weight " + num(h.weights[i]) + " (entry " + std::to_string(i) +
                       ") is not finite and >= 0");
    }
    for (const Eigen::Vector3f& p : s.outline_m)
      if (!p.allFinite()) bad(where, "an outline vertex is not finite");
    if (s.outline_triangles.size() % 3 != 0)
      bad(where, "outline has " + std::to_string(s.outline_triangles.size()) +
                     " triangle corners, not a multiple of 3");
    for (size_t i = 0; i < s.outline_triangles.size(); ++i)
      if (s.outline_triangles[i] >= s.outline_m.size())
        bad(where, "outline triangle corner " + std::to_string(i) + " is vertex " +
                       std::to_string(s.outline_triangles[i]) + " of " + std::to_string(s.outline_m.size()));
    if (!(s.mean_rgb.allFinite() && s.mean_rgb.minCoeff() >= 0 && s.mean_rgb.maxCoeff() <= 1))
      bad(where, "mean colour (" + num(s.mean_rgb.x()) + ", " + num(s.mean_rgb.y()) + ", " + num(s.mean_rgb.z()) +
                     ") is outside 0..1");
  }

  void line(const ModelLine& l, const std::string& where) {
    if (!(l.p0_m.allFinite() && l.p1_m.allFinite() && l.cov_p0_m2.allFinite() && l.cov_p1_m2.allFinite()))
      bad(where, "holds a value that is not finite (end point or covariance)");
    if (!unit(l.direction)) bad(where, "direction is not a finite unit vector");
    if (!(std::isfinite(l.length_m) && l.length_m >= 0)) bad(where, "length " + num(l.length_m) + " m is invalid");
    if (l.type < 0 || l.type >= kLineTypeCount)
      bad(where, "line type " + std::to_string(l.type) + " is unknown (0-" + std::to_string(kLineTypeCount - 1) +
                     "); a newer Facet may know it");
    if (l.support_px < 0) bad(where, "support " + std::to_string(l.support_px) + " px is negative");
    if (!fitsU32(l.label.size())) bad(where, "the label is longer than 4 GiB");
  }

  const std::string& name_;
  const std::string prefix_;
  int descriptor_cells_ = 0;  // 0: the map has no descriptor
};

// ------------------------------------------------------------------ writing

// `flags`: the operator's ignored/label (in a v2 record; the database keeps
// them in their own table, not in the features blob).
void encodeSurface(const ModelSurface& s, fmt::ByteWriter& w, bool flags) {
  w.f64s(s.n);
  w.f64(s.rho_m);
  w.f64s(s.centroid_m);
  w.f64s(s.R_model_surface);
  w.f64s(s.cov_s1_s2_rho);
  w.f64s(s.extent_m);
  w.i32(s.pixel_count);
  w.f64(s.area_m2);
  w.f64(s.informativeness);
  const descriptors::Histogram& h = s.descriptor;
  const size_t cells = std::min(h.cells.size(), h.weights.size());
  w.i32(h.samples);
  w.u32(uint32_t(cells));
  for (size_t i = 0; i < cells; ++i) w.u32(h.cells[i]);
  for (size_t i = 0; i < cells; ++i) w.f32(h.weights[i]);
  w.u32(uint32_t(s.samples_m.size()));
  for (const Eigen::Vector3f& p : s.samples_m) w.f32(p.x()), w.f32(p.y()), w.f32(p.z());
  w.u32(uint32_t(s.outline_m.size()));
  for (const Eigen::Vector3f& p : s.outline_m) w.f32(p.x()), w.f32(p.y()), w.f32(p.z());
  w.u32(uint32_t(s.outline_triangles.size()));
  for (uint32_t i : s.outline_triangles) w.u32(i);
  w.f32(s.mean_rgb.x()), w.f32(s.mean_rgb.y()), w.f32(s.mean_rgb.z());
  if (flags) w.u8(s.ignored ? 1 : 0), w.str(s.label);
}

void encodeLine(const ModelLine& l, fmt::ByteWriter& w, bool flags) {
  w.f64s(l.p0_m);
  w.f64s(l.p1_m);
  w.f64s(l.direction);
  w.f64(l.length_m);
  w.f64s(l.cov_p0_m2);
  w.f64s(l.cov_p1_m2);
  w.i32(l.type);
  w.i32(l.support_px);
  if (flags) w.u8(l.ignored ? 1 : 0), w.str(l.label);
}

void encodeFeatures(const LocalModel& lm, fmt::ByteWriter& w, bool flags) {
  w.u32(uint32_t(lm.surfaces.size()));
  for (const ModelSurface& s : lm.surfaces) encodeSurface(s, w, flags);
  w.u32(uint32_t(lm.lines.size()));
  for (const ModelLine& l : lm.lines) encodeLine(l, w, flags);
}

// ------------------------------------------------------------------ reading

std::vector<Eigen::Vector3f> readPoints(fmt::ByteReader& r, const char* what) {
  std::vector<Eigen::Vector3f> points(r.count(fmt::kSampleBytes, what));
  for (Eigen::Vector3f& p : points) {
    const float x = r.f32(), y = r.f32(), z = r.f32();
    p = Eigen::Vector3f(x, y, z);
  }
  return points;
}

bool readFlag(fmt::ByteReader& r) {
  const uint8_t v = r.u8();
  if (v > 1) r.fail("corrupt: " + r.context() + ": ignored flag is " + std::to_string(v) + ", not 0 or 1");
  return v == 1;
}

// version: 1 (v1 record), 2 (v2 record) or 0 (the database's features blob:
// the v2 record without the flags).
ModelSurface decodeSurface(fmt::ByteReader& r, uint32_t version) {
  ModelSurface s;
  r.f64s(s.n);
  s.rho_m = r.f64();
  r.f64s(s.centroid_m);
  r.f64s(s.R_model_surface);
  r.f64s(s.cov_s1_s2_rho);
  r.f64s(s.extent_m);
  s.pixel_count = r.i32();
  s.area_m2 = r.f64();
  s.informativeness = r.f64();
  descriptors::Histogram& h = s.descriptor;
  h.samples = r.i32();
  const uint32_t cells = r.count(fmt::kCellBytes, "histogram cells");
  h.cells.resize(cells);
  h.weights.resize(cells);
  for (uint32_t& c : h.cells) c = r.u32();
  for (float& v : h.weights) v = r.f32();
  s.samples_m = readPoints(r, "free-space samples");
  if (version == 1) return s;
  s.outline_m = readPoints(r, "outline vertices");
  s.outline_triangles.resize(r.count(fmt::kIndexBytes, "outline triangle corners"));
  for (uint32_t& i : s.outline_triangles) i = r.u32();
  const float red = r.f32(), green = r.f32(), blue = r.f32();
  s.mean_rgb = Eigen::Vector3f(red, green, blue);
  if (version == 2) s.ignored = readFlag(r), s.label = r.str("label");
  return s;
}

ModelLine decodeLine(fmt::ByteReader& r, uint32_t version) {
  ModelLine l;
  r.f64s(l.p0_m);
  r.f64s(l.p1_m);
  r.f64s(l.direction);
  l.length_m = r.f64();
  r.f64s(l.cov_p0_m2);
  r.f64s(l.cov_p1_m2);
  l.type = r.i32();
  l.support_px = r.i32();
  if (version == 2) l.ignored = readFlag(r), l.label = r.str("label");
  return l;
}

void decodeFeatures(fmt::ByteReader& r, uint32_t version, const std::string& context, LocalModel* lm) {
  const uint64_t surface_bytes = version == 1 ? fmt::kV1SurfaceMinBytes
                                 : version == 2 ? fmt::kSurfaceMinBytes
                                                : fmt::kSurfaceMinBytes - 5;  // no flags
  const uint64_t line_bytes = version == 1 ? fmt::kV1LineBytes
                              : version == 2 ? fmt::kLineMinBytes
                                             : fmt::kV1LineBytes;  // the blob's line: v1's
  const uint32_t surfaces = r.count(surface_bytes, "surfaces");
  lm->surfaces.clear();
  lm->surfaces.reserve(surfaces);
  for (uint32_t k = 0; k < surfaces; ++k) {
    r.setContext(context + " surface " + std::to_string(k));
    lm->surfaces.push_back(decodeSurface(r, version));
  }
  r.setContext(context);
  const uint32_t lines = r.count(line_bytes, "lines");
  lm->lines.clear();
  lm->lines.reserve(lines);
  for (uint32_t k = 0; k < lines; ++k) {
    r.setContext(context + " line " + std::to_string(k));
    lm->lines.push_back(decodeLine(r, version));
  }
  r.setContext(context);
}

}  // namespace

void format::encodeModel(const LocalModel& lm, ByteWriter& w) {
  w.i32(lm.id);
  w.str(lm.name);
  w.pose(lm.T_map_model);
  // One count for both lists (checkMap() ensures they match; unchecked
  // writes of a mismatch emit the shorter).
  const size_t sources = std::min(lm.source_frames.size(), lm.T_model_source.size());
  w.u32(uint32_t(sources));
  for (size_t s = 0; s < sources; ++s) w.str(lm.source_frames[s]), w.pose(lm.T_model_source[s]);
  w.str(lm.notes);
  w.u32(uint32_t(lm.tags.size()));
  for (const std::string& tag : lm.tags) w.str(tag);
  w.str(lm.edited_utc);
  w.f64s(lm.gravity);
  encodeFeatures(lm, w, true);
  w.u32(uint32_t(lm.thumbnail_jpeg.size()));
  w.bytes(reinterpret_cast<const char*>(lm.thumbnail_jpeg.data()), lm.thumbnail_jpeg.size());
}

LocalModel format::decodeModel(ByteReader& r, uint32_t version, const std::string& context) {
  LocalModel lm;
  r.setContext(context);
  lm.id = r.i32();
  lm.name = r.str("name");
  lm.T_map_model = r.pose();
  const uint32_t sources = r.count(kSourceMinBytes, "source frames");
  lm.source_frames.reserve(sources);
  lm.T_model_source.reserve(sources);
  for (uint32_t s = 0; s < sources; ++s) {
    lm.source_frames.push_back(r.str("source frame name"));
    lm.T_model_source.push_back(r.pose());
  }
  // v1 called the notes "annotation"; the name stays in v1's messages.
  lm.notes = r.str(version == 1 ? "annotation" : "notes");
  if (version >= 2) {
    lm.tags.resize(r.count(kTagMinBytes, "tags"));
    for (std::string& tag : lm.tags) tag = r.str("tag");
    lm.edited_utc = r.str("edit time");
  }
  r.f64s(lm.gravity);
  decodeFeatures(r, version, context, &lm);
  if (version >= 2) {
    const std::string jpeg = r.str("thumbnail");
    lm.thumbnail_jpeg.assign(jpeg.begin(), jpeg.end());
  }
  return lm;
}

void checkMap(const Map& map, const std::string& name, const std::string& prefix) {
  Checker(name, prefix).map(map);
}

void checkLocalModel(const LocalModel& lm, const std::string& descriptor, const std::string& name,
                     const std::string& prefix, const std::string& where) {
  Checker c(name, prefix);
  c.setDescriptor(descriptor);
  c.model(lm, where);
}

std::string encodeLocalModel(const LocalModel& lm) {
  std::string bytes;
  format::ByteWriter w(&bytes);
  format::encodeModel(lm, w);
  return bytes;
}

LocalModel decodeLocalModel(std::string_view bytes, const std::string& name, const std::string& where) {
  format::ByteReader r(bytes, name);
  LocalModel lm = format::decodeModel(r, 2, where);
  if (r.remaining() != 0)
    r.fail("corrupt: " + std::to_string(r.remaining()) + " bytes are left over after " + where);
  return lm;
}

std::string encodeModelFeatures(const LocalModel& lm) {
  std::string bytes;
  format::ByteWriter w(&bytes);
  encodeFeatures(lm, w, false);
  return bytes;
}

void decodeModelFeatures(std::string_view bytes, recognition::LocalModel* lm, const std::string& name,
                         const std::string& where) {
  format::ByteReader r(bytes, name);
  r.setContext(where);
  decodeFeatures(r, 0, where, lm);
  if (r.remaining() != 0)
    r.fail("corrupt: " + std::to_string(r.remaining()) + " bytes are left over after the features of " + where);
}

}  // namespace facet::maps
