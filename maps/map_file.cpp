#include "maps/map_file.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <istream>
#include <limits>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/descriptors/descriptor_spec.h"
#include "core/error.h"
#include "core/features/lines.h"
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

std::string at(size_t model, const char* kind, size_t index) {
  return "local model " + std::to_string(model) + " " + kind + " " + std::to_string(index);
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

class Checker {
 public:
  Checker(const std::string& name, const std::string& prefix) : name_(name), prefix_(prefix) {}

  void map(const Map& map) {
    try {
      map.camera.check("");
    } catch (const InputError& e) {
      bad("the camera", e.problem());
    }
    if (!map.descriptor.empty()) {
      try {
        descriptor_cells_ = descriptors::parseDescriptor(map.descriptor).cells();
      } catch (const std::invalid_argument& e) {
        // One line: the parser's message ends with the whole grammar.
        std::string why = e.what();
        why = why.substr(0, std::min(why.find(". Valid forms"), why.find('\n')));
        throw InputError(name_, prefix_ + why + " (not a descriptor this Facet knows)");
      }
    }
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
    for (size_t m = 0; m < map.models.size(); ++m) model(map.models[m], m);
  }

 private:
  [[noreturn]] void bad(const std::string& where, const std::string& problem) const {
    throw InputError(name_, prefix_ + where + ": " + problem);
  }

  void model(const LocalModel& lm, size_t m) {
    const auto where = [&] { return "local model " + std::to_string(m); };
    if (lm.id < 0 || size_t(lm.id) != m) bad(where(), "id " + std::to_string(lm.id) + " is not its index");
    if (const char* p = poseProblem(lm.T_map_model)) bad(where(), std::string("T_map_model ") + p);
    if (lm.source_frames.size() != lm.T_model_source.size())
      bad(where(), std::to_string(lm.source_frames.size()) + " source frames but " +
                       std::to_string(lm.T_model_source.size()) + " source poses");
    if (!lm.gravity.allFinite() || (!lm.gravity.isZero() && std::abs(lm.gravity.norm() - 1) > 1e-3))
      bad(where(), "gravity is neither a unit vector nor zero (unknown)");
    for (size_t s = 0; s < lm.T_model_source.size(); ++s)
      if (const char* p = poseProblem(lm.T_model_source[s]))
        bad(at(m, "source", s), std::string("pose ") + p);
    if (!fitsU32(lm.name.size()) || !fitsU32(lm.notes.size()) || !fitsU32(lm.source_frames.size()) ||
        !fitsU32(lm.surfaces.size()) || !fitsU32(lm.lines.size()) ||
        std::any_of(lm.source_frames.begin(), lm.source_frames.end(),
                    [](const std::string& f) { return !fitsU32(f.size()); }))
      bad(where(), "a string or list is too long for the format (4 GiB / 2^32 entries)");
    for (size_t k = 0; k < lm.surfaces.size(); ++k) surface(lm.surfaces[k], m, k);
    for (size_t k = 0; k < lm.lines.size(); ++k) line(lm.lines[k], m, k);
  }

  void surface(const ModelSurface& s, size_t m, size_t k) {
    const auto where = [&] { return at(m, "surface", k); };
    if (!unit(s.n))
      bad(where(), "normal (" + num(s.n.x()) + ", " + num(s.n.y()) + ", " + num(s.n.z()) +
                       ") is not a finite unit vector");
    if (!(std::isfinite(s.rho_m) && s.centroid_m.allFinite() && s.R_model_surface.allFinite() &&
          s.cov_s1_s2_rho.allFinite() && s.extent_m.allFinite() && std::isfinite(s.informativeness)))
      bad(where(),
          "holds a value that is not finite (rho, centroid, frame, covariance, extent or "
          "informativeness)");
    if (s.pixel_count < 0) bad(where(), "pixel count " + std::to_string(s.pixel_count) + " is negative");
    if (!(std::isfinite(s.area_m2) && s.area_m2 >= 0))
      bad(where(), "area " + num(s.area_m2) + " m^2 is invalid");
    const descriptors::Histogram& h = s.descriptor;
    if (h.cells.size() != h.weights.size())
      bad(where(), "histogram has " + std::to_string(h.cells.size()) + " cells but " +
                       std::to_string(h.weights.size()) + " weights");
    if (!fitsU32(h.cells.size())) bad(where(), "histogram has more than 2^32 cells");
    if (h.samples < 0) bad(where(), "histogram sample count " + std::to_string(h.samples) + " is negative");
    for (const Eigen::Vector3f& p : s.samples_m)
      if (!p.allFinite()) bad(where(), "a free-space sample is not finite");
    if (!h.cells.empty() && descriptor_cells_ == 0)
      bad(where(), "has a histogram but the map names no descriptor");
    for (size_t i = 0; i < h.cells.size(); ++i) {
      if (i > 0 && h.cells[i] <= h.cells[i - 1])
        bad(where(), "histogram cells are not strictly increasing (entry " + std::to_string(i) + ")");
      if (h.cells[i] >= uint32_t(descriptor_cells_))
        bad(where(), "histogram cell " + std::to_string(h.cells[i]) + " is outside the descriptor's " +
                         std::to_string(descriptor_cells_) + " cells");
      if (!(std::isfinite(h.weights[i]) && h.weights[i] >= 0))
        bad(where(), "histogram weight " + num(h.weights[i]) + " (entry " + std::to_string(i) +
                         ") is not finite and >= 0");
    }
  }

  void line(const ModelLine& l, size_t m, size_t k) {
    const auto where = [&] { return at(m, "line", k); };
    if (!(l.p0_m.allFinite() && l.p1_m.allFinite() && l.cov_p0_m2.allFinite() && l.cov_p1_m2.allFinite()))
      bad(where(), "holds a value that is not finite (end point or covariance)");
    if (!unit(l.direction)) bad(where(), "direction is not a finite unit vector");
    if (!(std::isfinite(l.length_m) && l.length_m >= 0))
      bad(where(), "length " + num(l.length_m) + " m is invalid");
    if (l.type < 0 || l.type >= kLineTypeCount)
      bad(where(), "line type " + std::to_string(l.type) + " is unknown (0-" +
                       std::to_string(kLineTypeCount - 1) + "); a newer Facet may know it");
    if (l.support_px < 0) bad(where(), "support " + std::to_string(l.support_px) + " px is negative");
  }

  const std::string& name_;
  const std::string prefix_;
  int descriptor_cells_ = 0;  // 0: the map has no descriptor
};

// ------------------------------------------------------------------ writing

void encodePayload(const Map& map, fmt::ByteWriter& w) {
  w.i32(map.camera.width);
  w.i32(map.camera.height);
  for (double v : {map.camera.fx, map.camera.fy, map.camera.cx, map.camera.cy}) w.f64(v);
  w.str(map.descriptor);
  w.str(map.source);
  w.u8(map.poses_known ? 1 : 0);
  w.u32(uint32_t(map.params.size()));
  for (const auto& [param, value] : map.params) w.str(param), w.f64(value);
  w.u32(uint32_t(map.models.size()));
  for (const LocalModel& lm : map.models) {
    w.i32(lm.id);
    w.str(lm.name);
    w.pose(lm.T_map_model);
    // One count for both lists (checkMap() ensures they match; unchecked
    // writes of a mismatch emit the shorter).
    const size_t sources = std::min(lm.source_frames.size(), lm.T_model_source.size());
    w.u32(uint32_t(sources));
    for (size_t s = 0; s < sources; ++s) w.str(lm.source_frames[s]), w.pose(lm.T_model_source[s]);
    w.str(lm.notes);
    w.f64s(lm.gravity);
    w.u32(uint32_t(lm.surfaces.size()));
    for (const ModelSurface& s : lm.surfaces) {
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
    }
    w.u32(uint32_t(lm.lines.size()));
    for (const ModelLine& l : lm.lines) {
      w.f64s(l.p0_m);
      w.f64s(l.p1_m);
      w.f64s(l.direction);
      w.f64(l.length_m);
      w.f64s(l.cov_p0_m2);
      w.f64s(l.cov_p1_m2);
      w.i32(l.type);
      w.i32(l.support_px);
    }
  }
}

// ------------------------------------------------------------------ reading

ModelSurface decodeSurface(fmt::ByteReader& r) {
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
  const uint32_t samples = r.count(fmt::kSampleBytes, "free-space samples");
  s.samples_m.resize(samples);
  for (Eigen::Vector3f& p : s.samples_m) {
    const float x = r.f32(), y = r.f32(), z = r.f32();
    p = Eigen::Vector3f(x, y, z);
  }
  return s;
}

ModelLine decodeLine(fmt::ByteReader& r) {
  ModelLine l;
  r.f64s(l.p0_m);
  r.f64s(l.p1_m);
  r.f64s(l.direction);
  l.length_m = r.f64();
  r.f64s(l.cov_p0_m2);
  r.f64s(l.cov_p1_m2);
  l.type = r.i32();
  l.support_px = r.i32();
  return l;
}

Map decodePayload(std::string_view payload, const std::string& name) {
  fmt::ByteReader r(payload, name);
  Map map;
  r.setContext("the camera");
  map.camera.width = r.i32();
  map.camera.height = r.i32();
  for (double* v : {&map.camera.fx, &map.camera.fy, &map.camera.cx, &map.camera.cy}) *v = r.f64();
  r.setContext("the map");
  map.descriptor = r.str("descriptor name");
  map.source = r.str("source");
  const uint8_t poses = r.u8();
  if (poses > 1) r.fail("poses_known is " + std::to_string(poses) + ", not 0 or 1");
  map.poses_known = poses == 1;
  const uint32_t params = r.count(fmt::kParamMinBytes, "parameters");
  map.params.reserve(params);
  for (uint32_t i = 0; i < params; ++i) {
    std::string param = r.str("parameter name");
    map.params.emplace_back(std::move(param), r.f64());
  }
  const uint32_t models = r.count(fmt::kModelMinBytes, "local models");
  map.models.resize(models);  // bounded: each takes >= kModelMinBytes of the payload
  for (uint32_t m = 0; m < models; ++m) {
    LocalModel& lm = map.models[m];
    const std::string where = "local model " + std::to_string(m);
    r.setContext(where);
    lm.id = r.i32();
    lm.name = r.str("name");
    lm.T_map_model = r.pose();
    const uint32_t sources = r.count(fmt::kSourceMinBytes, "source frames");
    lm.source_frames.reserve(sources);
    lm.T_model_source.reserve(sources);
    for (uint32_t s = 0; s < sources; ++s) {
      lm.source_frames.push_back(r.str("source frame name"));
      lm.T_model_source.push_back(r.pose());
    }
    lm.notes = r.str("annotation");
    r.f64s(lm.gravity);
    const uint32_t surfaces = r.count(fmt::kSurfaceMinBytes, "surfaces");
    lm.surfaces.reserve(surfaces);
    for (uint32_t k = 0; k < surfaces; ++k) {
      r.setContext(at(m, "surface", k));
      lm.surfaces.push_back(decodeSurface(r));
    }
    r.setContext(where);
    const uint32_t lines = r.count(fmt::kLineBytes, "lines");
    lm.lines.reserve(lines);
    for (uint32_t k = 0; k < lines; ++k) lm.lines.push_back(decodeLine(r));
  }
  if (r.remaining() != 0)
    r.fail("corrupt: " + std::to_string(r.remaining()) +
           " bytes of the payload are left over after the last local model");
  Checker(name, "invalid map: ").map(map);
  return map;
}

uint32_t le32(const char* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= uint32_t(static_cast<unsigned char>(p[i])) << (8 * i);
  return v;
}
uint64_t le64(const char* p) { return uint64_t(le32(p)) | uint64_t(le32(p + 4)) << 32; }

// Reads up to n bytes; fewer only at the end of the stream.
size_t readSome(std::istream& in, char* p, size_t n, const std::string& name) {
  in.read(p, std::streamsize(n));
  if (in.bad()) throw InputError(name, "read error (the device or file system failed)");
  return size_t(in.gcount());
}

std::string truncated(uint64_t at_byte, const std::string& of) {
  return "truncated: the file ends at byte " + std::to_string(at_byte) + " of " + of;
}

Map readMapUnguarded(std::istream& in, const std::string& name) {
  char head[fmt::kHeaderBytes];
  const size_t got = readSome(in, head, sizeof head, name);
  if (got == 0) throw InputError(name, "an empty file");
  if (std::memcmp(head, fmt::kMagic, std::min<size_t>(got, 8)) != 0)
    throw InputError(name, "not a Facet map (no FACETMAP header)");
  const std::string header_size = std::to_string(fmt::kHeaderBytes) + " (inside the header)";
  if (got < 12) throw InputError(name, truncated(got, header_size));
  const uint32_t version = le32(head + 8);
  if (version == 0) throw InputError(name, "corrupt: map format version 0 does not exist");
  if (version > uint32_t(kMapFormatVersion))
    throw InputError(name, "map format version " + std::to_string(version) +
                               " is newer than this Facet reads (" + std::to_string(kMapFormatVersion) +
                               "); rebuild the map or update Facet");
  if (got < fmt::kHeaderBytes) throw InputError(name, truncated(got, header_size));
  const uint64_t length = le64(head + 12);
  const uint32_t crc_expected = le32(head + 20);
  if (length > std::numeric_limits<uint64_t>::max() - fmt::kHeaderBytes)
    throw InputError(name, "corrupt: payload length " + std::to_string(length) + " is impossible");
  const uint64_t file_bytes = fmt::kHeaderBytes + length;

  // Read in growing chunks rather than allocating `length` up front: the
  // length is not trusted until the bytes are there.
  std::string payload;
  while (payload.size() < length) {
    const size_t chunk = size_t(
        std::min<uint64_t>(std::clamp<size_t>(payload.size(), 4096, 64u << 20), length - payload.size()));
    const size_t old = payload.size();
    payload.resize(old + chunk);
    const size_t n = readSome(in, &payload[old], chunk, name);
    payload.resize(old + n);
    if (n < chunk)
      throw InputError(name, truncated(fmt::kHeaderBytes + payload.size(), std::to_string(file_bytes)));
  }
  if (in.peek() != std::char_traits<char>::eof())
    throw InputError(name, "corrupt: the file goes on after the end of the map at byte " +
                               std::to_string(file_bytes) +
                               " (two files joined, or one overwritten in place?)");
  if (fmt::crc32(payload.data(), payload.size()) != crc_expected)
    throw InputError(name, "corrupt: checksum mismatch (the file was damaged or partly written)");
  return decodePayload(payload, name);
}

}  // namespace

void checkMap(const Map& map, const std::string& name, const std::string& prefix) {
  Checker(name, prefix).map(map);
}

std::string format::encodeMapUnchecked(const Map& map) {
  std::string file(kHeaderBytes, '\0');  // the header is filled in once the payload is known
  ByteWriter payload(&file);
  encodePayload(map, payload);
  const size_t length = file.size() - kHeaderBytes;
  std::string head;
  ByteWriter w(&head);
  w.bytes(kMagic, sizeof kMagic);
  w.u32(uint32_t(kMapFormatVersion));
  w.u64(length);
  w.u32(crc32(file.data() + kHeaderBytes, length));
  file.replace(0, kHeaderBytes, head);
  return file;
}

void writeMap(const Map& map, std::ostream& out, const std::string& name) {
  checkMap(map, name, "cannot save an invalid map: ");
  const std::string bytes = format::encodeMapUnchecked(map);
  const std::string failed = "write failed (disk full, or the stream was closed?)";
  try {
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.flush();
  } catch (const std::ios_base::failure&) {  // only when the caller enabled stream exceptions
    throw InputError(name, failed);
  }
  if (!out) throw InputError(name, failed);
}

Map readMap(std::istream& in, const std::string& name) {
  // Stream exceptions (if the caller enabled them) would turn "truncated"
  // into a bare std::ios_base::failure: read without, restore them after.
  struct RestoreExceptions {
    std::istream& in;
    std::ios::iostate mask;
    ~RestoreExceptions() {
      try {
        in.exceptions(mask);
      } catch (const std::ios_base::failure&) {  // the state the read left (eof) is in the mask
      }
    }
  } restore{in, in.exceptions()};
  in.exceptions(std::ios::goodbit);
  return readMapUnguarded(in, name);
}

void saveMap(const Map& map, const std::filesystem::path& path) {
  checkMap(map, path.string(), "cannot save an invalid map: ");
  writeFileAtomically(path, format::encodeMapUnchecked(map), Durability::kSynced);
}

Map loadMap(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a folder, not a map file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path, std::filesystem::exists(path, ec) ? "cannot open for reading" : "no such file");
  return readMap(in, path.string());
}

}  // namespace facet::maps
