// The map file (maps/map_file.h): every field round-trips bit-exactly
// through streams and paths; damaged, truncated, foreign and newer files and
// maps with impossible values give one InputError saying what is wrong;
// saving is atomic.
#include "maps/map_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>

#include "core/error.h"
#include "maps/map_file_format.h"
#include "map_samples.h"
#include "test_support.h"

namespace facet::maps {
namespace {

namespace fs = std::filesystem;
using recognition::LocalModel;
using recognition::Map;
using recognition::ModelLine;
using recognition::ModelSurface;
using test::TempDir;
using test::expectSameMap;
using test::randomMap;
using test::sameBits;
using test::smallMap;

// ------------------------------------------------------------ byte helpers

std::string encode(const Map& map) {
  std::ostringstream out;
  writeMap(map, out);
  return out.str();
}

Map decode(const std::string& bytes, const std::string& name = "test.fmap") {
  std::istringstream in(bytes);
  return readMap(in, name);
}

// Rewrites the header's payload length and checksum to match the bytes, so
// that a test reaches the payload parser with a deliberately bad payload.
std::string resealed(std::string file) {
  const uint64_t length = file.size() - format::kHeaderBytes;
  const uint32_t crc = format::crc32(file.data() + format::kHeaderBytes, length);
  for (int i = 0; i < 8; ++i) file[12 + i] = char((length >> (8 * i)) & 0xFF);
  for (int i = 0; i < 4; ++i) file[20 + i] = char((crc >> (8 * i)) & 0xFF);
  return file;
}

void putU32(std::string* file, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) (*file)[at + i] = char((v >> (8 * i)) & 0xFF);
}

// ------------------------------------------------------------ round trips

TEST(MapFileCrc, MatchesZlib) {
  EXPECT_EQ(format::crc32("", 0), 0u);
  EXPECT_EQ(format::crc32("123456789", 9), 0xCBF43926u);  // the CRC-32 check value
  EXPECT_EQ(format::crc32("56789", 5, format::crc32("1234", 4)), 0xCBF43926u);
}

TEST(MapFile, RoundTripsEveryFieldBitExactlyThroughAStream) {
  const Map map = randomMap(3);
  ASSERT_EQ(map.models[1].surfaces.size(), 3u);
  ASSERT_FALSE(map.models[0].surfaces[0].descriptor.empty());
  const std::string bytes = encode(map);
  const Map back = decode(bytes);
  expectSameMap(map, back);
  EXPECT_EQ(encode(back), bytes) << "a read map writes back to the same bytes";
}

TEST(MapFile, RoundTripsThroughAPath) {
  TempDir dir;
  const Map map = randomMap(2, 11);
  saveMap(map, dir / "chess.fmap");
  EXPECT_FALSE(fs::exists(dir / "chess.fmap.tmp"));
  expectSameMap(map, loadMap(dir / "chess.fmap"));
}

TEST(MapFile, EmptyMapRoundTrips) {
  const Map empty;
  const Map back = decode(encode(empty));
  expectSameMap(empty, back);
  EXPECT_TRUE(back.models.empty());
}

TEST(MapFile, HeaderFollowsTheDocumentedLayout) {
  const std::string bytes = encode(smallMap());
  ASSERT_GT(bytes.size(), format::kHeaderBytes);
  EXPECT_EQ(bytes.substr(0, 8), "FACETMAP");
  auto u = [&](size_t at, int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= uint64_t(uint8_t(bytes[at + i])) << (8 * i);
    return v;
  };
  EXPECT_EQ(u(8, 4), uint64_t(kMapFormatVersion));
  EXPECT_EQ(u(12, 8), bytes.size() - 24);
  EXPECT_EQ(u(20, 4), format::crc32(bytes.data() + 24, bytes.size() - 24));
  EXPECT_EQ(u(24, 4), 320u) << "the payload opens with the camera width";
  double fx;
  const uint64_t fx_bits = u(32, 8);
  std::memcpy(&fx, &fx_bits, 8);
  EXPECT_TRUE(sameBits(fx, 262.5 + 1e-9));
}

// The count checks rely on these being lower bounds, and tight ones.
TEST(MapFile, MinimumElementSizesMatchTheEncoding) {
  const auto encode = [](const Map& map) { return format::encodeMapUnchecked(map); };  // "" params too
  Map map;
  const size_t empty = encode(map).size();
  map.params.push_back({"", 0});
  EXPECT_EQ(encode(map).size() - empty, format::kParamMinBytes);
  map.params.clear();
  map.models.emplace_back();
  const size_t one_model = encode(map).size();
  EXPECT_EQ(one_model - empty, format::kModelMinBytes);
  map.models[0].source_frames.push_back("");
  map.models[0].T_model_source.push_back(Eigen::Isometry3d::Identity());
  const size_t with_source = encode(map).size();
  EXPECT_EQ(with_source - one_model, format::kSourceMinBytes);
  map.models[0].surfaces.emplace_back();
  const size_t with_surface = encode(map).size();
  EXPECT_EQ(with_surface - with_source, format::kSurfaceMinBytes);
  map.models[0].lines.emplace_back();
  const size_t with_line = encode(map).size();
  EXPECT_EQ(with_line - with_surface, format::kLineMinBytes);
  map.models[0].tags.push_back("");
  EXPECT_EQ(encode(map).size() - with_line, format::kTagMinBytes);
  map.models[0].tags.clear();
  map.descriptor = "RGB8";
  map.models[0].surfaces[0].descriptor = {{1}, {1.f}, 1};
  EXPECT_EQ(encode(map).size() - (with_line + 4), format::kCellBytes);
  // The features blob: the v2 lists without the 5 bytes of flags each.
  map.models[0].surfaces[0].descriptor = {};
  EXPECT_EQ(encodeModelFeatures(map.models[0]).size(),
            4 + format::kSurfaceMinBytes - 5 + 4 + format::kLineMinBytes - 5);
  EXPECT_EQ(format::kLineMinBytes - 5, format::kV1LineBytes);
}

TEST(MapFile, IdsNeedNotBeIndices) {
  Map map = randomMap(3);
  map.models[0].id = 17;
  map.models[2].id = 4;
  expectSameMap(map, decode(encode(map)));
}

TEST(MapFile, LocalModelRecordRoundTripsAndIsThePayloadsRecord) {
  const Map map = randomMap(3);
  const LocalModel& lm = map.models[2];
  const std::string record = encodeLocalModel(lm);
  Map one;
  one.models.push_back(decodeLocalModel(record, "log"));
  Map expected;
  expected.models.push_back(lm);
  expectSameMap(expected, one);
  // The file's payload holds exactly these bytes for the model.
  EXPECT_NE(encode(map).find(record), std::string::npos);
  EXPECT_INPUT_ERROR(decodeLocalModel(record + "x", "log", "local model id 2"),
                     "log: corrupt: 1 bytes are left over after local model id 2");
  EXPECT_INPUT_ERROR(decodeLocalModel(record.substr(0, record.size() - 3), "log", "local model id 2"),
                     "log: corrupt:");
}

TEST(MapFile, FeaturesBlobRoundTripsWithoutTheFlags) {
  const Map map = randomMap(3);
  LocalModel lm = map.models[1];
  LocalModel back;
  decodeModelFeatures(encodeModelFeatures(lm), &back, "db", "local model id 1");
  for (auto& s : lm.surfaces) s.ignored = false, s.label.clear();
  for (auto& l : lm.lines) l.ignored = false, l.label.clear();
  back.id = lm.id, back.name = lm.name, back.T_map_model = lm.T_map_model, back.notes = lm.notes;
  back.source_frames = lm.source_frames, back.T_model_source = lm.T_model_source, back.tags = lm.tags;
  back.edited_utc = lm.edited_utc, back.gravity = lm.gravity, back.thumbnail_jpeg = lm.thumbnail_jpeg;
  Map a, b;
  a.models.push_back(lm);
  b.models.push_back(back);
  expectSameMap(a, b);
  const std::string blob = encodeModelFeatures(map.models[1]);
  EXPECT_INPUT_ERROR(decodeModelFeatures(blob.substr(0, blob.size() - 1), &back, "db", "local model id 1"),
                     "db: corrupt: local model id 1 has 3 lines, more than the");
}

// ------------------------------------------------------------ format version 1

// The v1 writer, rebuilt from its documented layout (map_file.h): v1 files
// are the migration path and must keep loading.
std::string encodeV1(const Map& map) {
  std::string payload;
  format::ByteWriter w(&payload);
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
    w.u32(uint32_t(lm.source_frames.size()));
    for (size_t i = 0; i < lm.source_frames.size(); ++i) w.str(lm.source_frames[i]), w.pose(lm.T_model_source[i]);
    w.str(lm.notes);  // "annotation" in v1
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
      w.i32(s.descriptor.samples);
      w.u32(uint32_t(s.descriptor.cells.size()));
      for (uint32_t c : s.descriptor.cells) w.u32(c);
      for (float v : s.descriptor.weights) w.f32(v);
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
  std::string file;
  format::ByteWriter h(&file);
  h.bytes(format::kMagic, sizeof format::kMagic);
  h.u32(1);
  h.u64(payload.size());
  h.u32(format::crc32(payload.data(), payload.size()));
  return file + payload;
}

// What a v1 file can hold: the new fields at their defaults.
Map v1Subset(Map map) {
  for (LocalModel& lm : map.models) {
    lm.tags.clear();
    lm.edited_utc.clear();
    lm.thumbnail_jpeg.clear();
    for (ModelSurface& s : lm.surfaces) {
      s.outline_m.clear();
      s.outline_triangles.clear();
      s.mean_rgb.setZero();
      s.ignored = false;
      s.label.clear();
    }
    for (ModelLine& l : lm.lines) l.ignored = false, l.label.clear();
  }
  return map;
}

TEST(MapFileV1, ReadsEveryFieldWithDefaultsForTheNewOnes) {
  const Map v1 = v1Subset(randomMap(3));
  ASSERT_FALSE(v1.models[1].notes.empty());
  const std::string bytes = encodeV1(v1);
  const Map back = decode(bytes);
  expectSameMap(v1, back);
  // Saved again it becomes v2; reading that gives the same map.
  const std::string v2 = encode(back);
  EXPECT_EQ(v2[8], 2);
  expectSameMap(v1, decode(v2));
}

TEST(MapFileV1, ChecksAndErrorsUseV1Sizes) {
  const std::string bytes = encodeV1(v1Subset(smallMap()));
  for (size_t n = format::kHeaderBytes; n < bytes.size(); ++n)
    EXPECT_INPUT_ERROR(decode(resealed(bytes.substr(0, n))), "test.fmap: corrupt:") << "cut at " << n;
  Map bad = v1Subset(smallMap());
  bad.models[0].lines[0].type = 9;
  EXPECT_INPUT_ERROR(decode(encodeV1(bad)), "test.fmap: invalid map: local model 0 line 0: line type 9");
}

// A file the v1 writer itself wrote (smallMap() with notes "Flur\n", before
// the format went to v2): guards against encodeV1() sharing a misreading.
TEST(MapFileV1, FileWrittenByTheV1WriterLoads) {
  const fs::path golden = test::sourceDir() / "tests" / "golden" / "map_v1_small.fmap";
  const Map map = loadMap(golden);
  ASSERT_EQ(map.models.size(), 1u);
  EXPECT_EQ(map.models[0].notes, "Flur\n");
  EXPECT_EQ(map.descriptor, "HSV16S");
  EXPECT_EQ(map.source, "/data/7-scenes/chess/seq-01");
  ASSERT_EQ(map.models[0].surfaces.size(), 1u);
  EXPECT_EQ(map.models[0].surfaces[0].descriptor.cells, (std::vector<uint32_t>{2, 5, 40}));
  ASSERT_EQ(map.models[0].lines.size(), 1u);
  EXPECT_FALSE(map.models[0].lines[0].ignored);
  EXPECT_TRUE(map.models[0].tags.empty());
}

// ------------------------------------------------------------ broken files

TEST(MapFileErrors, EmptyFile) { EXPECT_INPUT_ERROR(decode(""), "test.fmap: an empty file"); }

TEST(MapFileErrors, NotAMap) {
  EXPECT_INPUT_ERROR(decode("\x89PNG\r\n\x1a\n0000000000000000000000000000"),
                     "test.fmap: not a Facet map (no FACETMAP header)");
  EXPECT_INPUT_ERROR(decode("FACE"), "truncated: the file ends at byte 4 of 24");
  EXPECT_INPUT_ERROR(decode("FACX"), "not a Facet map");
}

TEST(MapFileErrors, NewerAndImpossibleVersions) {
  std::string bytes = encode(smallMap());
  putU32(&bytes, 8, 7);
  EXPECT_INPUT_ERROR(decode(bytes),
                     "test.fmap: map format version 7 is newer than this Facet reads (2); rebuild the map or "
                     "update Facet");
  // A newer version may lay out the rest of its header differently: the
  // version alone decides.
  EXPECT_INPUT_ERROR(decode(bytes.substr(0, 12)), "version 7 is newer");
  putU32(&bytes, 8, 0);
  EXPECT_INPUT_ERROR(decode(bytes), "corrupt: map format version 0 does not exist");
}

TEST(MapFileErrors, TruncatedSaysWhere) {
  const std::string bytes = encode(smallMap());
  const std::string total = std::to_string(bytes.size());
  EXPECT_INPUT_ERROR(decode(bytes.substr(0, 10)),
                     "truncated: the file ends at byte 10 of 24 (inside the header)");
  EXPECT_INPUT_ERROR(decode(bytes.substr(0, 23)), "truncated: the file ends at byte 23 of 24");
  EXPECT_INPUT_ERROR(decode(bytes.substr(0, 24)), "truncated: the file ends at byte 24 of " + total);
  EXPECT_INPUT_ERROR(decode(bytes.substr(0, 100)), "truncated: the file ends at byte 100 of " + total);
  EXPECT_INPUT_ERROR(decode(bytes.substr(0, bytes.size() - 1)),
                     "truncated: the file ends at byte " + std::to_string(bytes.size() - 1) + " of " + total);
}

TEST(MapFileErrors, EveryPrefixThrowsInputError) {
  const std::string bytes = encode(smallMap());
  ASSERT_LT(bytes.size(), 2000u);
  for (size_t n = 0; n < bytes.size(); ++n) {
    try {
      decode(bytes.substr(0, n));
      ADD_FAILURE() << "a " << n << "-byte prefix of " << bytes.size() << " bytes was read";
    } catch (const InputError&) {
    }
  }
  // Also when the header is resealed to match the cut, so the payload parser
  // sees every cut (beyond the header's own checks).
  for (size_t n = format::kHeaderBytes; n < bytes.size(); ++n)
    EXPECT_INPUT_ERROR(decode(resealed(bytes.substr(0, n))), "test.fmap: corrupt:") << "cut at " << n;
}

TEST(MapFileErrors, FlippedPayloadByteFailsTheChecksum) {
  const std::string bytes = encode(smallMap());
  for (size_t at : {size_t(24), bytes.size() / 2, bytes.size() - 1}) {
    std::string damaged = bytes;
    damaged[at] = char(damaged[at] ^ 0x10);
    EXPECT_INPUT_ERROR(decode(damaged),
                       "corrupt: checksum mismatch (the file was damaged or partly written)");
  }
}

TEST(MapFileErrors, TrailingBytesAreRejected) {
  EXPECT_INPUT_ERROR(decode(encode(smallMap()) + "x"), "corrupt: the file goes on after the end of the map");
}

TEST(MapFileErrors, FlagOtherThanZeroOrOne) {
  Map map = smallMap();
  map.models[0].lines[0].label.clear();
  map.models[0].lines[0].ignored = true;
  map.models[0].thumbnail_jpeg.clear();
  std::string bytes = encode(map);
  // The model ends with the line's flag, its empty label and the empty thumbnail.
  ASSERT_EQ(bytes[bytes.size() - 9], 1);
  bytes[bytes.size() - 9] = 2;
  EXPECT_INPUT_ERROR(decode(resealed(bytes)), "corrupt: local model 0 line 0: ignored flag is 2, not 0 or 1");
}

TEST(MapFileErrors, LengthFieldDisagreeingWithTheContent) {
  const std::string bytes = encode(smallMap());
  EXPECT_INPUT_ERROR(decode(resealed(bytes + std::string(4, '\0'))),
                     "corrupt: 4 bytes of the payload are left over after the last local model");
  Map no_lines = smallMap();
  no_lines.models[0].lines.clear();
  const std::string cut = encode(no_lines);
  EXPECT_INPUT_ERROR(decode(resealed(cut.substr(0, cut.size() - 2))),
                     "corrupt: the payload ends inside local model 0 (its length field disagrees");
}

TEST(MapFileErrors, CountsAreCheckedAgainstTheBytesLeft) {
  Map map = smallMap();
  LocalModel& lm = map.models[0];
  lm.surfaces.clear();
  lm.lines.clear();
  lm.tags.clear();
  lm.edited_utc.clear();
  lm.thumbnail_jpeg.clear();
  const std::string bytes = encode(map);
  // With no surfaces, lines and thumbnail the model ends with their three u32 counts.
  std::string huge = bytes;
  putU32(&huge, huge.size() - 12, 4000000000u);
  EXPECT_INPUT_ERROR(decode(resealed(huge)),
                     "corrupt: local model 0 has 4000000000 surfaces, more than the 8 bytes left can hold");
  huge = bytes;
  putU32(&huge, huge.size() - 8, 0xFFFFFFFFu);
  EXPECT_INPUT_ERROR(decode(resealed(huge)), "corrupt: local model 0 has 4294967295 lines");
  huge = bytes;
  putU32(&huge, huge.size() - 4, 5);
  EXPECT_INPUT_ERROR(decode(resealed(huge)), "corrupt: local model 0: thumbnail of 5 bytes, but only 0 bytes");
  // Before the gravity (3 f64): the notes (""), the tag count and the edit time ("").
  huge = bytes;
  putU32(&huge, huge.size() - 12 - 24 - 4, 1u << 30);
  EXPECT_INPUT_ERROR(decode(resealed(huge)), "corrupt: local model 0: edit time of 1073741824 bytes");
  huge = bytes;
  putU32(&huge, huge.size() - 12 - 24 - 8, 1u << 30);
  EXPECT_INPUT_ERROR(decode(resealed(huge)), "corrupt: local model 0 has 1073741824 tags");
  huge = bytes;
  putU32(&huge, huge.size() - 12 - 24 - 12, 1u << 31);
  EXPECT_INPUT_ERROR(decode(resealed(huge)),
                     "corrupt: local model 0: notes of 2147483648 bytes, but only 44 bytes are left");
  // The model count sits after the params; an empty map ends with it.
  std::string models = encode(Map{});
  putU32(&models, models.size() - 4, 123456789u);
  EXPECT_INPUT_ERROR(decode(resealed(models)), "corrupt: the map has 123456789 local models");
}

// Each mutation makes a map that writeMap() refuses and readMap() rejects
// (the reader is given the unchecked encoding).
struct BadValue {
  const char* what;
  std::function<void(Map*)> mutate;
  std::string message;
};

TEST(MapFileErrors, ImpossibleValuesAreRejectedOnReadAndWrite) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<BadValue> cases = {
      {"intrinsics", [](Map* m) { m->camera.fx = -1; }, "the camera: invalid intrinsics: focal lengths"},
      {"image size", [](Map* m) { m->camera.width = 0; }, "the camera: invalid intrinsics: image size 0x240"},
      {"descriptor", [](Map* m) { m->descriptor = "RGB99"; }, "descriptor 'RGB99': "},
      {"no descriptor", [](Map* m) { m->descriptor = ""; },
       "local model 0 surface 0: has a histogram but the map names no descriptor"},
      {"param value", [=](Map* m) { m->params[1].second = nan; },
       "parameter lines.min_length_m: value nan is not"},
      {"param twice", [](Map* m) { m->params.push_back(m->params[0]); },
       "parameter planes.min_pixels: appears twice"},
      {"param name", [](Map* m) { m->params[0].first = ""; }, "the parameters: a parameter has no name"},
      {"id", [](Map* m) { m->models[1].id = 0; }, "local model 1: id 0 appears twice (ids are unique)"},
      {"negative id", [](Map* m) { m->models[0].id = -2; }, "local model 0: id -2 is negative"},
      {"empty tag", [](Map* m) { m->models[1].tags.push_back(""); }, "local model 1: a tag is empty"},
      {"tag twice", [](Map* m) { m->models[1].tags.push_back("kitchen"); },
       "local model 1: tag \"kitchen\" appears twice"},
      {"edit time", [](Map* m) { m->models[1].edited_utc = "2026-12-18 14:20"; },
       "local model 1: edit time \"2026-12-18 14:20\" is not of the form 2026-12-18T14:20:00Z"},
      {"thumbnail", [](Map* m) { m->models[1].thumbnail_jpeg = {0x89, 'P', 'N', 'G'}; },
       "local model 1: the thumbnail is not a JPEG image"},
      {"triangle corners", [](Map* m) { m->models[1].surfaces[0].outline_triangles.pop_back(); },
       "local model 1 surface 0: outline has"},
      {"triangle vertex", [](Map* m) { m->models[1].surfaces[1].outline_triangles[2] = 99; },
       "local model 1 surface 1: outline triangle corner 2 is vertex 99 of"},
      {"outline nan", [=](Map* m) { m->models[0].surfaces[0].outline_m[1].y() = float(nan); },
       "local model 0 surface 0: an outline vertex is not finite"},
      {"mean colour", [](Map* m) { m->models[0].surfaces[1].mean_rgb.x() = 1.5f; },
       "local model 0 surface 1: mean colour (1.5, 1, 0) is outside 0..1"},
      {"pose", [=](Map* m) { m->models[1].T_map_model(0, 3) = inf; },
       "local model 1: T_map_model is not finite"},
      {"rotation", [](Map* m) { m->models[0].T_map_model.linear() *= 1.01; },
       "local model 0: T_map_model is not rigid"},
      {"overflowing pose", [](Map* m) { m->models[0].T_map_model.linear().row(0) << 1e200, -1e200, 1e200; },
       "local model 0: T_map_model is not rigid"},
      {"reflection", [](Map* m) { m->models[0].T_model_source[0].linear().col(0) *= -1; },
       "local model 0 source 0: pose is not rigid"},
      {"source counts", [](Map* m) { m->models[1].T_model_source.pop_back(); },
       "local model 1: 2 source frames but 1 source poses"},
      {"normal", [](Map* m) { m->models[1].surfaces[2].n *= 0.5; }, "local model 1 surface 2: normal ("},
      {"normal nan", [=](Map* m) { m->models[0].surfaces[0].n.x() = nan; }, "is not a finite unit vector"},
      {"covariance", [=](Map* m) { m->models[0].surfaces[1].cov_s1_s2_rho(2, 2) = inf; },
       "local model 0 surface 1: holds a value that is not finite"},
      {"pixels", [](Map* m) { m->models[0].surfaces[0].pixel_count = -3; }, "pixel count -3 is negative"},
      {"cells order",
       [](Map* m) {
         m->models[0].surfaces[0].descriptor.cells = {2, 2, 40};
       },
       "local model 0 surface 0: histogram cells are not strictly increasing (entry 1)"},
      {"cell range",
       [](Map* m) {
         m->models[0].surfaces[0].descriptor.cells = {2, 5, 48};
       },
       "histogram cell 48 is outside the descriptor's 48 cells"},
      {"weight", [](Map* m) { m->models[0].surfaces[0].descriptor.weights[1] = -0.5f; },
       "histogram weight -0.5 (entry 1) is not finite and >= 0"},
      {"weight nan", [](Map* m) { m->models[0].surfaces[0].descriptor.weights[0] = std::nanf(""); },
       "histogram weight nan (entry 0)"},
      {"samples", [](Map* m) { m->models[0].surfaces[0].descriptor.samples = -1; },
       "histogram sample count -1"},
      {"line direction", [](Map* m) { m->models[1].lines[2].direction = Eigen::Vector3d::Zero(); },
       "local model 1 line 2: direction is not a finite unit vector"},
      {"line type", [](Map* m) { m->models[0].lines[0].type = 3; }, "line type 3 is unknown (0-2)"},
      {"line end", [=](Map* m) { m->models[0].lines[0].p1_m.z() = -nan; },
       "line 0: holds a value that is not"},
      {"line length", [](Map* m) { m->models[0].lines[0].length_m = -1; }, "length -1 m is invalid"},
  };
  for (const BadValue& c : cases) {
    SCOPED_TRACE(c.what);
    Map map = randomMap(2);
    map.models[0].surfaces[0].descriptor = {{2, 5, 40}, {0.25f, 0.5f, 0.25f}, 12};
    ASSERT_NO_THROW(encode(map));
    c.mutate(&map);
    EXPECT_INPUT_ERROR(encode(map), "map: cannot save an invalid map: ", c.message);
    if (std::string(c.what) == "source counts") continue;  // the format cannot express this one
    EXPECT_INPUT_ERROR(decode(format::encodeMapUnchecked(map)), "test.fmap: invalid map: ", c.message);
  }
}

TEST(MapFileErrors, StreamExceptionsStillGiveInputError) {
  const std::string bytes = encode(smallMap());
  std::istringstream in(bytes.substr(0, 50));
  in.exceptions(std::ios::failbit | std::ios::badbit | std::ios::eofbit);
  EXPECT_INPUT_ERROR(readMap(in, "x.fmap"), "truncated: the file ends at byte 50");
  EXPECT_EQ(in.exceptions(), std::ios::failbit | std::ios::badbit | std::ios::eofbit);
  std::istringstream ok(bytes);
  ok.exceptions(std::ios::failbit | std::ios::badbit | std::ios::eofbit);
  EXPECT_NO_THROW(readMap(ok));
}

TEST(MapFileErrors, FailedOutputStream) {
  std::ostringstream out;
  out.setstate(std::ios::badbit);
  EXPECT_INPUT_ERROR(writeMap(smallMap(), out, "out.fmap"), "out.fmap: write failed");
}

// ------------------------------------------------------------ paths

TEST(MapFilePaths, MissingFileAndFolderNameThePath) {
  TempDir dir;
  const fs::path missing = dir / "nope.fmap";
  EXPECT_INPUT_ERROR(loadMap(missing), missing.string() + ": no such file");
  EXPECT_INPUT_ERROR(loadMap(dir.path()), dir.path().string() + ": is a folder, not a map file");
  test::writeText(dir / "empty.fmap", "");
  EXPECT_INPUT_ERROR(loadMap(dir / "empty.fmap"), (dir / "empty.fmap").string() + ": an empty file");
}

TEST(MapFilePaths, SaveIntoAMissingFolderLeavesNothing) {
  TempDir dir;
  const fs::path path = dir / "no-such-folder" / "m.fmap";
  EXPECT_INPUT_ERROR(saveMap(smallMap(), path), path.string(), "does not exist");
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  EXPECT_FALSE(fs::exists(dir / "no-such-folder"));
}

TEST(MapFilePaths, SaveReplacesAnExistingMap) {
  TempDir dir;
  const fs::path path = dir / "m.fmap";
  saveMap(randomMap(3), path);
  const Map second = smallMap();
  saveMap(second, path);
  expectSameMap(second, loadMap(path));
  EXPECT_EQ(std::vector<fs::path>(fs::directory_iterator(dir.path()), fs::directory_iterator()),
            std::vector<fs::path>{path});
}

TEST(MapFilePaths, FailedSaveLeavesTheOldMapUntouched) {
  TempDir dir;
  const fs::path path = dir / "m.fmap";
  const Map old = smallMap();
  saveMap(old, path);
  const auto before = test::readBytes(path);
  Map bad = randomMap(2);
  bad.models[1].id = -5;
  EXPECT_INPUT_ERROR(saveMap(bad, path), path.string() + ": cannot save an invalid map: local model 1: id -5");
  EXPECT_EQ(test::readBytes(path), before);
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  // A rename that fails (a folder is in the way) removes its temporary file.
  fs::create_directories(dir / "folder.fmap" / "inside");
  EXPECT_INPUT_ERROR(saveMap(old, dir / "folder.fmap"), (dir / "folder.fmap").string() + ": cannot write");
  EXPECT_FALSE(fs::exists(dir / "folder.fmap.tmp"));
}

// Regenerates the fuzz target's seeds (tests/fuzz/corpus/map_file/):
//   map_file_test --gtest_also_run_disabled_tests --gtest_filter='*WriteFuzzSeeds'
TEST(MapFileSeeds, DISABLED_WriteFuzzSeeds) {
  const fs::path dir = test::sourceDir() / "tests" / "fuzz" / "corpus" / "map_file";
  fs::create_directories(dir);
  Map small = smallMap();
  small.models[0].notes = "Flur\n";
  small.models[0].tags = {"Flur"};
  small.models[0].edited_utc = "2026-12-18T14:20:00Z";
  small.models[0].thumbnail_jpeg = {0xFF, 0xD8, 0xFF, 0xD9};
  small.models[0].lines[0].label = "Kante";
  const std::string valid = encode(small);
  test::writeText(dir / "small.fmap", valid);
  test::writeText(dir / "truncated.fmap", valid.substr(0, valid.size() / 2));
  test::writeText(dir / "empty_map.fmap", encode(Map{}));
  test::writeText(dir / "small_v1.fmap", encodeV1(v1Subset(small)));
  Map bad = small;
  bad.models[0].surfaces[0].descriptor.cells = {5, 2, 40};
  test::writeText(dir / "unsorted_cells.fmap", format::encodeMapUnchecked(bad));
  bad = small;
  bad.models[0].surfaces[0].outline_triangles[1] = 77;
  test::writeText(dir / "bad_triangle.fmap", format::encodeMapUnchecked(bad));
}

}  // namespace
}  // namespace facet::maps
