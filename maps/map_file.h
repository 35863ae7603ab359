// The map file (.fmap): a recognition::Map in a versioned, checksummed
// binary format. Saving never leaves a half-written map behind: the bytes go
// to PATH.tmp, which is flushed to disk and renamed over PATH. A damaged or
// partly written file is caught on loading by its length and checksum.
//
// Byte layout, format version 2 (enough to write a reader elsewhere).
// Little-endian throughout. i32/u32/u64: two's-complement/unsigned integers;
// f32/f64: IEEE-754 binary32/binary64; u8 flag: 0 or 1; str: u32 byte count,
// then the bytes (UTF-8, no terminator); mat3: 9 f64, row-major; pose: 12
// f64, the 3x4 block [R | t] row-major (the bottom row 0 0 0 1 is implied).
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
//   u32 M, then M local model records (encodeLocalModel() writes one):
//     i32       id (unique in the map, >= 0)
//     str       name
//     pose      T_map_model
//     u32 S, then S sources: str frame name, pose T_model_source
//     str       notes
//     u32 T, then T tags: str (non-empty, unique)
//     str       edited_utc ("" or "2026-12-18T14:20:00Z")
//     f64 x3    gravity in the model frame (unit, or zero: unknown)
//     u32 K, then K surfaces:
//       f64 x3 n, f64 rho_m, f64 x3 centroid_m, mat3 R_model_surface, mat3 cov_s1_s2_rho,
//       f64 x4 extent_m, i32 pixel_count, f64 area_m2, f64 informativeness,
//       histogram: i32 samples, u32 C, C x u32 cells (strictly increasing), C x f32 weights
//       u32 P, then P free-space samples: f32 x3 (model frame, m)
//       u32 V, then V outline vertices: f32 x3 (model frame, m)
//       u32 I, then I x u32 outline triangle corners (I % 3 == 0, each < V)
//       f32 x3 mean_rgb (sRGB, each in [0, 1])
//       u8 ignored, str label
//     u32 L, then L lines:
//       f64 x3 p0_m, f64 x3 p1_m, f64 x3 direction, f64 length_m, mat3 cov_p0_m2,
//       mat3 cov_p1_m2, i32 type (features::LineType), i32 support_px,
//       u8 ignored, str label
//     u32 J, then J bytes: the thumbnail JPEG (J = 0: none)
//
// Format version 1 (still read; the migration path of older maps) is the same
// without tags, edited_utc, the surfaces' outline / mean_rgb / ignored /
// label, the lines' ignored / label and the thumbnail; its notes field was
// called the annotation. Those fields read as their defaults.
//
// A reader rejects: trailing bytes after the payload, payload bytes left over
// after the last model, and values a writer would not write (see checkMap()).
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>
#include <string_view>

#include "core/recognition/local_model.h"

namespace facet::maps {

inline constexpr int kMapFormatVersion = 2;  // written; 1 is still read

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
// pose that is not rigid (1e-6), a negative or repeated id, source frames
// and poses of different counts, a negative count or size, an unknown line
// type, an empty or repeated parameter name, an empty or repeated tag, an
// edit time not of the form 2026-12-18T14:20:00Z, a thumbnail that is not a
// JPEG, an outline triangle corner outside the outline or a corner count
// that is not a multiple of 3, a mean colour outside [0, 1].
void checkMap(const recognition::Map& map, const std::string& name, const std::string& prefix = "");
// The same checks for one local model of a map whose descriptor is
// `descriptor`; `where` names it in messages ("local model id 7").
void checkLocalModel(const recognition::LocalModel& lm, const std::string& descriptor, const std::string& name,
                     const std::string& prefix, const std::string& where);

// One local model as its v2 record (the layout above) and back: the map
// database's edit log keeps local models so. decodeLocalModel checks the
// structure (InputError(name, "corrupt: <where> ...")) but not the values:
// run checkLocalModel() on what it returns. Neither touches `depth`.
std::string encodeLocalModel(const recognition::LocalModel& lm);
recognition::LocalModel decodeLocalModel(std::string_view bytes, const std::string& name,
                                         const std::string& where = "the local model");
// Only the features: u32 K surfaces and u32 L lines as in the v2 record but
// without the operator's flags (each surface ends with mean_rgb, each line
// with support_px). The map database's features blob; the flags live in its
// own table, so that flagging a feature does not rewrite the blob.
// decodeModelFeatures replaces lm->surfaces and lm->lines (flags cleared).
std::string encodeModelFeatures(const recognition::LocalModel& lm);
void decodeModelFeatures(std::string_view bytes, recognition::LocalModel* lm, const std::string& name,
                         const std::string& where);

}  // namespace facet::maps
