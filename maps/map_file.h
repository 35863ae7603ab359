// The map file (.fmap): a recognition::Map in a versioned, checksummed
// binary format. Saving never leaves a half-written map behind: the bytes go
// to PATH.tmp, which is flushed to disk and renamed over PATH. A damaged or
// partly written file is caught on loading by its length and checksum.
//
// Byte layout, format version 1 (enough to write a reader elsewhere).
// Little-endian throughout. i32/u32/u64: two's-complement/unsigned integers;
// f32/f64: IEEE-754 binary32/binary64; str: u32 byte count, then the bytes
// (UTF-8, no terminator); mat3: 9 f64, row-major; pose: 12 f64, the 3x4 block
// [R | t] row-major (the bottom row 0 0 0 1 is implied).
//
//   offset  size  field
//   0       8     magic "FACETMAP" (ASCII)
//   8       4     u32 format version        (these two are the same in every version;
//                                             the rest may change with the version)
//   12      8     u64 payload byte count P
//   20      4     u32 CRC-32 of the payload (zlib's: reflected polynomial 0xEDB88320,
//                 initial value and final xor 0xFFFFFFFF)
//   24      P     payload; the file ends with it
//
// Payload:
//   camera      i32 width, i32 height, f64 fx, f64 fy, f64 cx, f64 cy   (pixels)
//   str         descriptor spec name of the histograms ("" = none)
//   str         source (the recording the map was built from)
//   u8          poses_known (0 or 1)
//   u32 N, then N params:   str name, f64 value
//   u32 M, then M local models:
//     i32       id (equals its index)
//     str       name
//     pose      T_map_model
//     u32 S, then S sources: str frame name, pose T_model_source
//     str       annotation
//     f64 x3    gravity in the model frame (unit, or zero: unknown)
//     u32 K, then K surfaces:
//       f64 x3 n, f64 rho_m, f64 x3 centroid_m, mat3 R_model_surface, mat3 cov_s1_s2_rho,
//       f64 x4 extent_m, i32 pixel_count, f64 area_m2, f64 informativeness,
//       histogram: i32 samples, u32 C, C x u32 cells (strictly increasing), C x f32 weights
//       u32 P, then P free-space samples: f32 x3 (model frame, m)
//     u32 L, then L lines:
//       f64 x3 p0_m, f64 x3 p1_m, f64 x3 direction, f64 length_m, mat3 cov_p0_m2,
//       mat3 cov_p1_m2, i32 type (features::LineType), i32 support_px
//
// A reader rejects: trailing bytes after the payload, payload bytes left over
// after the last model, and values a writer would not write (see checkMap()).
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>

#include "core/recognition/local_model.h"

namespace facet::maps {

inline constexpr int kMapFormatVersion = 1;

// Writes `map` to `out`. Throws InputError(name, ...) when the stream fails,
// and before writing anything when the map holds values readMap() would
// reject (a map that cannot be loaded again must not replace a good one).
void writeMap(const recognition::Map& map, std::ostream& out, const std::string& name = "map");
// Reads a map written by writeMap(); throws InputError(name, problem) on
// anything wrong with the bytes, and nothing else. A map without local models
// is valid here (the caller decides whether that is an error).
recognition::Map readMap(std::istream& in, const std::string& name = "map");

// Writes PATH.tmp, syncs it and renames it over PATH; on failure the
// temporary file is removed and an existing map at PATH is left untouched.
void saveMap(const recognition::Map& map, const std::filesystem::path& path);
// Errors name the path.
recognition::Map loadMap(const std::filesystem::path& path);

// Throws InputError(name, "<prefix>local model 3 surface 2: ...") when `map`
// holds a value the file format does not allow: bad intrinsics, an unknown
// descriptor, a histogram that is not strictly increasing / with a cell
// outside the descriptor / with a weight that is negative or not finite, a
// non-finite number, a normal or line direction that is not unit (1e-3), a
// pose that is not rigid (1e-6), an id that is not its index, source frames
// and poses of different counts, a negative count or size, an unknown line
// type, an empty or repeated parameter name.
void checkMap(const recognition::Map& map, const std::string& name, const std::string& prefix = "");

}  // namespace facet::maps
