#include "maps/map_file.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <istream>
#include <limits>
#include <ostream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "maps/map_file_format.h"

namespace facet::maps {

using recognition::LocalModel;
using recognition::Map;

namespace {

namespace fmt = format;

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
  for (const LocalModel& lm : map.models) fmt::encodeModel(lm, w);
}

Map decodePayload(std::string_view payload, uint32_t version, const std::string& name) {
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
  const uint32_t models =
      r.count(version == 1 ? fmt::kV1ModelMinBytes : fmt::kModelMinBytes, "local models");
  map.models.reserve(models);  // bounded: each takes >= the minimum record of the payload
  for (uint32_t m = 0; m < models; ++m)
    map.models.push_back(fmt::decodeModel(r, version, "local model " + std::to_string(m)));
  if (r.remaining() != 0)
    r.fail("corrupt: " + std::to_string(r.remaining()) +
           " bytes of the payload are left over after the last local model");
  checkMap(map, name, "invalid map: ");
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
  return decodePayload(payload, version, name);
}

}  // namespace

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
