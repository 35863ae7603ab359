// The reader of maps/map_json.h: JSON text -> recognition::Map, checked
// against the schema (maps/map_json_schema.md) field by field, then by
// checkMap() as the binary reader is.
#include <algorithm>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "core/error.h"
#include "maps/base64.h"
#include "maps/map_file.h"
#include "maps/map_json.h"
#include "maps/map_json_detail.h"

namespace facet::maps::json_detail {

using recognition::LocalModel;
using recognition::Map;
using recognition::ModelLine;
using recognition::ModelSurface;

namespace {

using Json = nlohmann::ordered_json;

constexpr int64_t kInt32Min = std::numeric_limits<int32_t>::min();
constexpr int64_t kInt32Max = std::numeric_limits<int32_t>::max();
constexpr int64_t kUint32Max = std::numeric_limits<uint32_t>::max();

// Where a value sits in the document ("models[3].surfaces[7].n"): a chain
// of stack frames, turned into text only for a message, so reading a large
// map builds no path strings.
struct Where {
  const Where* up = nullptr;  // nullptr: the document itself
  std::string_view key;       // a member name, unless `item`
  size_t index = 0;           // an array element's index, if `item`
  bool item = false;

  Where field(std::string_view k) const { return Where{this, k, 0, false}; }
  Where at(size_t i) const { return Where{this, {}, i, true}; }

  std::string str() const {
    if (up == nullptr) return "";
    std::string s = up->str();
    if (item) return s + "[" + std::to_string(index) + "]";
    const bool plain = !key.empty() && !std::isdigit(static_cast<unsigned char>(key[0])) &&
                       std::all_of(key.begin(), key.end(), [](char c) {
                         return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                       });
    // Parameter names have dots: params["planes.min_pixels"].
    if (plain) return s + (s.empty() ? "" : ".") + std::string(key);
    return s + "[" + Json(std::string(key)).dump() + "]";
  }
};

// "a string", "an array", "-3.5": what was found instead.
std::string describe(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::boolean: return j.get<bool>() ? "true" : "false";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float: return j.dump();
    case Json::value_t::string: return "a string";
    case Json::value_t::array: return "an array of " + std::to_string(j.size());
    case Json::value_t::object: return "an object";
    default: return "binary data";
  }
}

class Reader {
 public:
  explicit Reader(const std::string& name) : name_(name) {}

  Map map(const Json& doc) {
    const Where root;
    if (!doc.is_object()) fail(root, "expected a JSON object at the top level, got " + describe(doc));
    // Format and version first: a newer version may have fields this one
    // would call unknown, and "newer" is the message that helps.
    const Json& format = need(doc, root, "format");
    if (!format.is_string() || format.get_ref<const std::string&>() != kMapJsonFormat)
      fail(root.field("format"), std::string("expected \"") + kMapJsonFormat + "\", got " +
                                     (format.is_string() ? format.dump() : describe(format)) +
                                     " (not a Facet map)");
    const Where at_version = root.field("version");
    const Json& version = need(doc, root, "version");
    if (!version.is_number_integer()) fail(at_version, "expected a whole number, got " + describe(version));
    const bool newer = version.is_number_unsigned() ? version.get<uint64_t>() > uint64_t(kMapJsonVersion)
                                                    : version.get<int64_t>() > kMapJsonVersion;
    if (newer)
      fail(at_version, "map JSON version " + version.dump() + " is newer than this Facet reads (" +
                           std::to_string(kMapJsonVersion) + "); update Facet");
    if (version.get<int64_t>() < 1) fail(at_version, version.dump() + " does not exist (versions start at 1)");
    onlyKnown(doc, root,
              {"format", "version", "camera", "descriptor", "source", "poses_known", "params", "models"});
    Map map;
    camera(need(doc, root, "camera"), root.field("camera"), &map.camera);
    if (const Json* v = find(doc, "descriptor")) map.descriptor = string(*v, root.field("descriptor"));
    if (const Json* v = find(doc, "source")) map.source = string(*v, root.field("source"));
    if (const Json* v = find(doc, "poses_known")) map.poses_known = boolean(*v, root.field("poses_known"));
    if (const Json* v = find(doc, "params")) {
      const Where at = root.field("params");
      object(*v, at);
      for (auto it = v->begin(); it != v->end(); ++it)
        map.params.emplace_back(it.key(), number(it.value(), at.field(it.key())));
    }
    const Where at = root.field("models");
    const Json& models = array(need(doc, root, "models"), at);
    // Grown one element at a time rather than sized up front: a short
    // document of many empty objects must not allocate a large map first.
    for (size_t m = 0; m < models.size(); ++m) model(models[m], at.at(m), &map.models.emplace_back());
    return map;
  }

 private:
  [[noreturn]] void fail(const Where& at, const std::string& problem) const {
    const std::string where = at.str();
    throw InputError(name_, where.empty() ? problem : where + ": " + problem);
  }

  static const Json* find(const Json& obj, const char* key) {
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  const Json& need(const Json& obj, const Where& at, const char* key) const {
    const Json* v = find(obj, key);
    if (v == nullptr) fail(at, std::string("missing field \"") + key + "\"");
    return *v;
  }
  // Unknown members are rejected, not skipped: with optional fields a typo
  // ("lable") would otherwise lose the value without a word.
  void onlyKnown(const Json& obj, const Where& at, std::initializer_list<const char*> known) const {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      if (std::any_of(known.begin(), known.end(), [&](const char* k) { return it.key() == k; })) continue;
      std::string list;
      for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      fail(at, "unknown field " + Json(it.key()).dump() + " (known: " + list + ")");
    }
  }

  const Json& object(const Json& j, const Where& at) const {
    if (!j.is_object()) fail(at, "expected an object, got " + describe(j));
    return j;
  }
  const Json& array(const Json& j, const Where& at) const {
    if (!j.is_array()) fail(at, "expected an array, got " + describe(j));
    return j;
  }
  // An array of exactly n elements: "expected 3 numbers, got 2".
  const Json& array(const Json& j, const Where& at, size_t n, const std::string& what) const {
    if (!j.is_array()) fail(at, "expected an array of " + std::to_string(n) + " " + what + ", got " + describe(j));
    if (j.size() != n)
      fail(at, "expected " + std::to_string(n) + " " + what + ", got " + std::to_string(j.size()));
    return j;
  }

  double number(const Json& j, const Where& at) const {
    if (!j.is_number()) fail(at, "expected a number, got " + describe(j));
    const double v = j.get<double>();
    // The parser turns a literal beyond the double range into infinity.
    if (!std::isfinite(v)) fail(at, "the number is beyond the range of a double (1.8e308)");
    return v;
  }
  // f32 fields: the nearest float. The writer writes a float's exact double,
  // so its own values come back unchanged.
  float f32(const Json& j, const Where& at) const {
    const double v = number(j, at);
    if (!(std::abs(v) < kFloatRoundsFiniteBelow))
      fail(at, j.dump() + " is beyond the range of a 32-bit float (3.4e38)");
    return nearestFloat(v);
  }
  int64_t integer(const Json& j, const Where& at, int64_t lo, int64_t hi) const {
    const auto range = [&] { return " from " + std::to_string(lo) + " to " + std::to_string(hi); };
    if (!j.is_number_integer()) fail(at, "expected a whole number" + range() + ", got " + describe(j));
    if (j.is_number_unsigned()) {
      const uint64_t u = j.get<uint64_t>();
      if (hi < 0 || u > uint64_t(hi)) fail(at, "expected a whole number" + range() + ", got " + j.dump());
      return int64_t(u);
    }
    const int64_t v = j.get<int64_t>();
    if (v < lo || v > hi) fail(at, "expected a whole number" + range() + ", got " + j.dump());
    return v;
  }
  int int32(const Json& j, const Where& at) const { return int(integer(j, at, kInt32Min, kInt32Max)); }
  uint32_t uint32(const Json& j, const Where& at) const { return uint32_t(integer(j, at, 0, kUint32Max)); }
  bool boolean(const Json& j, const Where& at) const {
    if (!j.is_boolean()) fail(at, "expected true or false, got " + describe(j));
    return j.get<bool>();
  }
  std::string string(const Json& j, const Where& at) const {
    if (!j.is_string()) fail(at, "expected a string, got " + describe(j));
    return j.get<std::string>();
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector(const Json& j, const Where& at) const {
    array(j, at, N, "numbers");
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = number(j[size_t(i)], at.at(size_t(i)));
    return v;
  }
  Eigen::Vector3f vector3f(const Json& j, const Where& at) const {
    array(j, at, 3, "numbers");
    Eigen::Vector3f v;
    for (int i = 0; i < 3; ++i) v[i] = f32(j[size_t(i)], at.at(size_t(i)));
    return v;
  }
  Eigen::Matrix3d matrix3(const Json& j, const Where& at) const {  // rows
    array(j, at, 3, "rows of 3 numbers");
    Eigen::Matrix3d m;
    for (size_t r = 0; r < 3; ++r) m.row(Eigen::Index(r)) = vector<3>(j[r], at.at(r)).transpose();
    return m;
  }
  Eigen::Isometry3d pose(const Json& j, const Where& at) const {
    object(j, at);
    onlyKnown(j, at, {"R", "t"});
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  // bottom row exactly 0 0 0 1
    T.linear() = matrix3(need(j, at, "R"), at.field("R"));
    T.translation() = vector<3>(need(j, at, "t"), at.field("t"));
    return T;
  }
  std::vector<Eigen::Vector3f> points(const Json& j, const Where& at) const {
    array(j, at);
    std::vector<Eigen::Vector3f> ps(j.size());
    for (size_t i = 0; i < j.size(); ++i) ps[i] = vector3f(j[i], at.at(i));
    return ps;
  }

  void camera(const Json& j, const Where& at, PinholeIntrinsics* k) const {
    object(j, at);
    onlyKnown(j, at, {"width", "height", "fx", "fy", "cx", "cy"});
    k->width = int32(need(j, at, "width"), at.field("width"));
    k->height = int32(need(j, at, "height"), at.field("height"));
    k->fx = number(need(j, at, "fx"), at.field("fx"));
    k->fy = number(need(j, at, "fy"), at.field("fy"));
    k->cx = number(need(j, at, "cx"), at.field("cx"));
    k->cy = number(need(j, at, "cy"), at.field("cy"));
  }

  void model(const Json& j, const Where& at, LocalModel* lm) const {
    object(j, at);
    onlyKnown(j, at,
              {"id", "name", "T_map_model", "sources", "notes", "tags", "edited_utc", "gravity", "surfaces", "lines",
               "thumbnail_jpeg"});
    lm->id = int32(need(j, at, "id"), at.field("id"));
    if (const Json* v = find(j, "name")) lm->name = string(*v, at.field("name"));
    lm->T_map_model = pose(need(j, at, "T_map_model"), at.field("T_map_model"));
    if (const Json* v = find(j, "sources")) {
      const Where w = at.field("sources");
      array(*v, w);
      for (size_t s = 0; s < v->size(); ++s) {
        const Json& src = (*v)[s];
        const Where ws = w.at(s);
        object(src, ws);
        onlyKnown(src, ws, {"frame", "T_model_source"});
        lm->source_frames.push_back(string(need(src, ws, "frame"), ws.field("frame")));
        lm->T_model_source.push_back(pose(need(src, ws, "T_model_source"), ws.field("T_model_source")));
      }
    }
    if (const Json* v = find(j, "notes")) lm->notes = string(*v, at.field("notes"));
    if (const Json* v = find(j, "tags")) {
      const Where w = at.field("tags");
      array(*v, w);
      for (size_t i = 0; i < v->size(); ++i) lm->tags.push_back(string((*v)[i], w.at(i)));
    }
    if (const Json* v = find(j, "edited_utc")) lm->edited_utc = string(*v, at.field("edited_utc"));
    if (const Json* v = find(j, "gravity")) lm->gravity = vector<3>(*v, at.field("gravity"));
    if (const Json* v = find(j, "surfaces")) {
      const Where w = at.field("surfaces");
      array(*v, w);
      for (size_t k = 0; k < v->size(); ++k) surface((*v)[k], w.at(k), &lm->surfaces.emplace_back());
    }
    if (const Json* v = find(j, "lines")) {
      const Where w = at.field("lines");
      array(*v, w);
      for (size_t k = 0; k < v->size(); ++k) line((*v)[k], w.at(k), &lm->lines.emplace_back());
    }
    if (const Json* v = find(j, "thumbnail_jpeg")) {
      const Where w = at.field("thumbnail_jpeg");
      std::string problem;
      if (!decodeBase64(string(*v, w), &lm->thumbnail_jpeg, &problem)) fail(w, "not base64: " + problem);
    }
  }

  void surface(const Json& j, const Where& at, ModelSurface* s) const {
    object(j, at);
    onlyKnown(j, at,
              {"n", "rho_m", "centroid_m", "R_model_surface", "cov_s1_s2_rho", "extent_m", "pixel_count", "area_m2",
               "informativeness", "descriptor", "samples_m", "outline_m", "outline_triangles", "mean_rgb", "ignored",
               "label"});
    s->n = vector<3>(need(j, at, "n"), at.field("n"));
    s->rho_m = number(need(j, at, "rho_m"), at.field("rho_m"));
    s->centroid_m = vector<3>(need(j, at, "centroid_m"), at.field("centroid_m"));
    s->R_model_surface = matrix3(need(j, at, "R_model_surface"), at.field("R_model_surface"));
    s->cov_s1_s2_rho = matrix3(need(j, at, "cov_s1_s2_rho"), at.field("cov_s1_s2_rho"));
    s->extent_m = vector<4>(need(j, at, "extent_m"), at.field("extent_m"));
    s->pixel_count = int32(need(j, at, "pixel_count"), at.field("pixel_count"));
    s->area_m2 = number(need(j, at, "area_m2"), at.field("area_m2"));
    s->informativeness = number(need(j, at, "informativeness"), at.field("informativeness"));
    if (const Json* v = find(j, "descriptor")) histogram(*v, at.field("descriptor"), &s->descriptor);
    if (const Json* v = find(j, "samples_m")) s->samples_m = points(*v, at.field("samples_m"));
    if (const Json* v = find(j, "outline_m")) s->outline_m = points(*v, at.field("outline_m"));
    if (const Json* v = find(j, "outline_triangles")) {
      const Where w = at.field("outline_triangles");
      array(*v, w);
      s->outline_triangles.reserve(3 * v->size());
      for (size_t t = 0; t < v->size(); ++t) {
        const Where wt = w.at(t);
        const Json& tri = array((*v)[t], wt, 3, "vertex indices");
        for (size_t c = 0; c < 3; ++c) s->outline_triangles.push_back(uint32(tri[c], wt.at(c)));
      }
    }
    if (const Json* v = find(j, "mean_rgb")) s->mean_rgb = vector3f(*v, at.field("mean_rgb"));
    if (const Json* v = find(j, "ignored")) s->ignored = boolean(*v, at.field("ignored"));
    if (const Json* v = find(j, "label")) s->label = string(*v, at.field("label"));
  }

  void histogram(const Json& j, const Where& at, descriptors::Histogram* h) const {
    object(j, at);
    onlyKnown(j, at, {"samples", "cells", "weights"});
    h->samples = int32(need(j, at, "samples"), at.field("samples"));
    const Where wc = at.field("cells");
    const Json& cells = array(need(j, at, "cells"), wc);
    const Where ww = at.field("weights");
    const Json& weights = array(need(j, at, "weights"), ww, cells.size(), "numbers (one per cell)");
    h->cells.resize(cells.size());
    h->weights.resize(cells.size());
    for (size_t i = 0; i < cells.size(); ++i) {
      h->cells[i] = uint32(cells[i], wc.at(i));
      h->weights[i] = f32(weights[i], ww.at(i));
    }
  }

  void line(const Json& j, const Where& at, ModelLine* l) const {
    object(j, at);
    onlyKnown(j, at,
              {"p0_m", "p1_m", "direction", "length_m", "cov_p0_m2", "cov_p1_m2", "type", "support_px", "ignored",
               "label"});
    l->p0_m = vector<3>(need(j, at, "p0_m"), at.field("p0_m"));
    l->p1_m = vector<3>(need(j, at, "p1_m"), at.field("p1_m"));
    l->direction = vector<3>(need(j, at, "direction"), at.field("direction"));
    l->length_m = number(need(j, at, "length_m"), at.field("length_m"));
    l->cov_p0_m2 = matrix3(need(j, at, "cov_p0_m2"), at.field("cov_p0_m2"));
    l->cov_p1_m2 = matrix3(need(j, at, "cov_p1_m2"), at.field("cov_p1_m2"));
    l->type = int32(need(j, at, "type"), at.field("type"));
    l->support_px = int32(need(j, at, "support_px"), at.field("support_px"));
    if (const Json* v = find(j, "ignored")) l->ignored = boolean(*v, at.field("ignored"));
    if (const Json* v = find(j, "label")) l->label = string(*v, at.field("label"));
  }

  const std::string& name_;
};

}  // namespace

Map mapFromJsonText(const std::string& text, const std::string& name) {
  Json doc;
  try {
    doc = Json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // "[json.exception.parse_error.101] parse error at line 2, column 5: syntax error ..."
    std::string why = e.what();
    why = why.substr(std::min(why.size(), why.find("] ") + 2));
    const std::string lead = "parse error at ";
    if (why.compare(0, lead.size(), lead) == 0) why = why.substr(lead.size());
    throw InputError(name, "not valid JSON at byte " + std::to_string(e.byte) + ", " + why);
  } catch (const nlohmann::json::out_of_range& e) {
    // 406, a literal beyond the double range ("1e400"); the parser gives no position.
    std::string why = e.what();
    why = why.substr(std::min(why.size(), why.find("] ") + 2));
    throw InputError(name, "not valid JSON for a map: " + why + " (beyond the range of a double, 1.8e308)");
  }
  Map map = Reader(name).map(doc);
  // The value checks are the binary reader's, so both accept the same maps.
  checkMap(map, name, "invalid map: ");
  checkDisplayFields(map, name, "invalid map: ");
  return map;
}

}  // namespace facet::maps::json_detail
