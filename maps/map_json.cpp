#include "maps/map_json.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <istream>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "maps/base64.h"
#include "maps/map_file.h"
#include "maps/map_json_detail.h"

namespace facet::maps {

using recognition::LocalModel;
using recognition::Map;
using recognition::ModelLine;
using recognition::ModelSurface;
// Ordered: objects keep their members in the order written (the schema's
// order, readable) and read (params keep theirs, so a round trip is exact).
using Json = nlohmann::ordered_json;

namespace json_detail {

// checkMap() (in this branch) knows nothing of outlines and colours yet; the
// JSON path still must not accept or write what it cannot represent.
void checkDisplayFields(const Map& map, const std::string& name, const std::string& prefix) {
  for (size_t m = 0; m < map.models.size(); ++m) {
    const LocalModel& lm = map.models[m];
    for (size_t k = 0; k < lm.surfaces.size(); ++k) {
      const ModelSurface& s = lm.surfaces[k];
      const auto bad = [&](const std::string& problem) {
        throw InputError(name, prefix + "local model " + std::to_string(m) + " surface " + std::to_string(k) +
                                   ": " + problem);
      };
      if (s.outline_triangles.size() % 3 != 0)
        bad(std::to_string(s.outline_triangles.size()) + " outline triangle indices, not a multiple of 3");
      for (uint32_t i : s.outline_triangles)
        if (i >= s.outline_m.size())
          bad("outline triangle index " + std::to_string(i) + " is outside its " +
              std::to_string(s.outline_m.size()) + " vertices");
      for (const Eigen::Vector3f& v : s.outline_m)
        if (!v.allFinite()) bad("an outline vertex is not finite");
      if (!s.mean_rgb.allFinite()) bad("the mean colour is not finite");
    }
  }
}

}  // namespace json_detail

namespace {

// ------------------------------------------------------------------ writing

// Doubles go in as JSON floats: nlohmann writes the shortest text that
// reads back to the same bits (and "300.0", not "300", so they stay floats).
//
// A float goes in as the double nearest to its shortest decimal form (0.1f
// as 0.1, not 0.10000000149011612): outlines are most of a map's numbers,
// and this halves their text. The reader rounds to the nearest float; the
// check here guarantees that gives f back, else f's exact double is used.
double shortFloat(float f) {
  char text[32];
  const std::to_chars_result end = std::to_chars(text, text + sizeof text, f);
  double d = 0;
  const std::from_chars_result read = std::from_chars(text, end.ptr, d);
  const float back = json_detail::nearestFloat(d);  // as the reader will
  if (end.ec != std::errc() || read.ec != std::errc() || std::memcmp(&back, &f, sizeof f) != 0) return double(f);
  return d;
}
double jsonNumber(double d) { return d; }
double jsonNumber(float f) { return shortFloat(f); }

template <typename Derived>
Json rows(const Eigen::DenseBase<Derived>& m) {  // a vector: flat; a matrix: an array of rows
  Json out = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    if (m.cols() == 1) {
      out.push_back(jsonNumber(m(r, 0)));
      continue;
    }
    Json row = Json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(jsonNumber(m(r, c)));
    out.push_back(std::move(row));
  }
  return out;
}

Json pose(const Eigen::Isometry3d& T) {
  return Json{{"R", rows(Eigen::Matrix3d(T.linear()))}, {"t", rows(Eigen::Vector3d(T.translation()))}};
}

Json points(const std::vector<Eigen::Vector3f>& ps) {
  Json out = Json::array();
  for (const Eigen::Vector3f& p : ps) out.push_back(rows(p));
  return out;
}

Json surfaceJson(const ModelSurface& s) {
  Json weights = Json::array();
  for (float w : s.descriptor.weights) weights.push_back(shortFloat(w));
  Json triangles = Json::array();
  for (size_t i = 0; i + 2 < s.outline_triangles.size(); i += 3)
    triangles.push_back({s.outline_triangles[i], s.outline_triangles[i + 1], s.outline_triangles[i + 2]});
  return Json{{"n", rows(s.n)},
              {"rho_m", s.rho_m},
              {"centroid_m", rows(s.centroid_m)},
              {"R_model_surface", rows(s.R_model_surface)},
              {"cov_s1_s2_rho", rows(s.cov_s1_s2_rho)},
              {"extent_m", rows(s.extent_m)},
              {"pixel_count", s.pixel_count},
              {"area_m2", s.area_m2},
              {"informativeness", s.informativeness},
              {"descriptor",
               {{"samples", s.descriptor.samples}, {"cells", s.descriptor.cells}, {"weights", std::move(weights)}}},
              {"samples_m", points(s.samples_m)},
              {"outline_m", points(s.outline_m)},
              {"outline_triangles", std::move(triangles)},
              {"mean_rgb", rows(s.mean_rgb)},
              {"ignored", s.ignored},
              {"label", s.label}};
}

Json lineJson(const ModelLine& l) {
  return Json{{"p0_m", rows(l.p0_m)},
              {"p1_m", rows(l.p1_m)},
              {"direction", rows(l.direction)},
              {"length_m", l.length_m},
              {"cov_p0_m2", rows(l.cov_p0_m2)},
              {"cov_p1_m2", rows(l.cov_p1_m2)},
              {"type", l.type},
              {"support_px", l.support_px},
              {"ignored", l.ignored},
              {"label", l.label}};
}

Json modelJson(const LocalModel& lm) {
  Json sources = Json::array();
  for (size_t s = 0; s < lm.source_frames.size(); ++s)  // checkMap(): as many poses as frames
    sources.push_back({{"frame", lm.source_frames[s]}, {"T_model_source", pose(lm.T_model_source[s])}});
  Json surfaces = Json::array(), lines = Json::array();
  for (const ModelSurface& s : lm.surfaces) surfaces.push_back(surfaceJson(s));
  for (const ModelLine& l : lm.lines) lines.push_back(lineJson(l));
  return Json{{"id", lm.id},
              {"name", lm.name},
              {"T_map_model", pose(lm.T_map_model)},
              {"sources", std::move(sources)},
              {"notes", lm.notes},
              {"tags", lm.tags},
              {"edited_utc", lm.edited_utc},
              {"gravity", rows(lm.gravity)},
              {"surfaces", std::move(surfaces)},
              {"lines", std::move(lines)},
              // Last: a long opaque string is easier to skip past at the end.
              {"thumbnail_jpeg", encodeBase64(lm.thumbnail_jpeg)}};
}

// Everything but the local models, which are printed one at a time.
Json mapHeaderJson(const Map& map) {
  Json params = Json::object();
  for (const auto& [param, value] : map.params) params[param] = value;
  const PinholeIntrinsics& k = map.camera;
  return Json{{"format", kMapJsonFormat},
              {"version", kMapJsonVersion},
              {"camera", {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}}},
              {"descriptor", map.descriptor},
              {"source", map.source},
              {"poses_known", map.poses_known},
              {"params", std::move(params)}};
}

// A value printed on one line: scalars, arrays of scalars or of arrays of
// scalars (vectors, matrices, point lists), and small objects holding such
// arrays (a pose, a histogram). Everything else is indented, one member per line, so a map reads
// (and diffs) by field without a line per matrix entry.
bool isFlat(const Json& j) {
  if (j.is_array()) {
    for (const Json& e : j)
      if (e.is_structured() && !(e.is_array() && std::none_of(e.begin(), e.end(), [](const Json& x) {
                                   return x.is_structured();
                                 })))
        return false;
    return true;
  }
  if (j.is_object()) {  // a pose or a histogram: arrays and numbers; parameters are not
    if (j.size() > 3 || std::none_of(j.begin(), j.end(), [](const Json& e) { return e.is_array(); })) return false;
    for (const Json& e : j)
      if (e.is_object() || (e.is_array() && !isFlat(e))) return false;
    return true;
  }
  return true;
}

void print(const Json& j, int depth, std::string* out) {
  if (isFlat(j) || j.empty()) {
    out->append(j.dump());
    return;
  }
  const std::string inner(size_t(depth + 1) * 2, ' ');
  const bool object = j.is_object();
  out->append(object ? "{\n" : "[\n");
  bool first = true;
  for (auto it = j.begin(); it != j.end(); ++it) {
    out->append(first ? "" : ",\n");
    first = false;
    out->append(inner);
    if (object) out->append(Json(it.key()).dump()).append(": ");
    print(it.value(), depth + 1, out);
  }
  out->append("\n").append(size_t(depth) * 2, ' ').append(object ? "}" : "]");
}

}  // namespace

std::string mapToJson(const Map& map, const std::string& name) {
  checkMap(map, name, "cannot export an invalid map: ");
  json_detail::checkDisplayFields(map, name, "cannot export an invalid map: ");
  std::string text;
  try {
    // The header, then "models" one local model at a time: a whole map's
    // JSON tree would take several times the memory of its text.
    print(mapHeaderJson(map), 0, &text);
    text.resize(text.size() - 2);  // reopen the object: drop "\n}"
    text.append(",\n  \"models\": [");
    for (size_t m = 0; m < map.models.size(); ++m) {
      text.append(m == 0 ? "\n    " : ",\n    ");
      print(modelJson(map.models[m]), 2, &text);
    }
    text.append(map.models.empty() ? "]\n}" : "\n  ]\n}");
  } catch (const nlohmann::json::type_error& e) {  // 316: a string that is not UTF-8
    std::string why = e.what();
    why = why.substr(why.find(']') + 2);
    throw InputError(name, "cannot export: a name, note, tag, label, source or parameter name is not UTF-8 "
                           "text, which JSON requires (" + why + ")");
  }
  text.push_back('\n');
  return text;
}

void writeMapJson(const Map& map, std::ostream& out, const std::string& name) {
  const std::string text = mapToJson(map, name);
  const std::string failed = "write failed (disk full, or the stream was closed?)";
  try {
    out.write(text.data(), std::streamsize(text.size()));
    out.flush();
  } catch (const std::ios_base::failure&) {  // only when the caller enabled stream exceptions
    throw InputError(name, failed);
  }
  if (!out) throw InputError(name, failed);
}

Map readMapJson(std::istream& in, const std::string& name) {
  // Read the bytes first: parse errors then carry the byte offset, and
  // stream exceptions (if the caller enabled them) are off while reading.
  const std::ios::iostate mask = in.exceptions();
  std::string text;
  try {
    in.exceptions(std::ios::goodbit);
    char chunk[1 << 16];
    while (in.read(chunk, sizeof chunk) || in.gcount() > 0) text.append(chunk, size_t(in.gcount()));
    const bool bad = in.bad();
    try {
      in.exceptions(mask);
    } catch (const std::ios_base::failure&) {  // the state the read left (eof) is in the mask
    }
    if (bad) throw InputError(name, "read error (the device or file system failed)");
  } catch (const std::ios_base::failure&) {
    throw InputError(name, "read error (the device or file system failed)");
  }
  return json_detail::mapFromJsonText(text, name);
}

void exportMapJson(const Map& map, const std::filesystem::path& path) {
  writeFileAtomically(path, mapToJson(map, path.string()), Durability::kSynced);
}

Map importMapJson(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a folder, not a map JSON file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path, std::filesystem::exists(path, ec) ? "cannot open for reading" : "no such file");
  return readMapJson(in, path.string());
}

}  // namespace facet::maps
