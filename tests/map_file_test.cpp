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
#include "test_support.h"

namespace facet::maps {
namespace {

namespace fs = std::filesystem;
using recognition::LocalModel;
using recognition::Map;
using recognition::ModelLine;
using recognition::ModelSurface;
using test::TempDir;

// ------------------------------------------------------------ test maps

Eigen::Isometry3d randomPose(std::mt19937& rng) {
  std::normal_distribution<double> g(0, 1);
  const Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = Eigen::Vector3d(g(rng), g(rng), g(rng)) * 3;
  return T;
}

Eigen::Matrix3d randomMatrix(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = u(rng);
  return m;
}

// Descriptor HSV16S: 48 cells.
descriptors::Histogram randomHistogram(std::mt19937& rng) {
  descriptors::Histogram h;
  std::uniform_real_distribution<float> w(0.01f, 1.f);
  float sum = 0;
  for (uint32_t c = 0; c < 48; ++c)
    if (rng() % 3 == 0) h.cells.push_back(c), h.weights.push_back(w(rng)), sum += h.weights.back();
  for (float& v : h.weights) v /= sum;
  h.samples = int(rng() % 5000) + 1;
  return h;
}

ModelSurface randomSurface(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  ModelSurface s;
  s.R_model_surface = randomPose(rng).linear();
  s.n = s.R_model_surface.col(2);
  s.centroid_m = Eigen::Vector3d(u(rng), u(rng), 2 + u(rng));
  s.rho_m = -std::abs(s.n.dot(s.centroid_m)) - 0.1;
  s.cov_s1_s2_rho = randomMatrix(rng) * 1e-4;
  s.cov_s1_s2_rho(0, 1) = 4.9406564584124654e-324;                        // the smallest subnormal
  s.extent_m = Eigen::Vector4d(-0.7 * std::abs(u(rng)), 0.9, -0.0, 0.1);  // -0.0 keeps its sign
  s.pixel_count = int(rng() % 100000);
  s.area_m2 = 1.5 * std::abs(u(rng));
  s.informativeness = std::abs(u(rng)) * 1e-3;
  s.descriptor = randomHistogram(rng);
  for (int k = 0; k < int(rng() % 5); ++k) s.samples_m.push_back(Eigen::Vector3f(float(u(rng)), float(u(rng)), 2.f));
  return s;
}

ModelLine randomLine(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2, 2);
  ModelLine l;
  l.p0_m = Eigen::Vector3d(u(rng), u(rng), 3 + u(rng));
  l.p1_m = Eigen::Vector3d(u(rng), u(rng), 3 + u(rng));
  l.direction = (l.p1_m - l.p0_m).normalized();
  l.length_m = (l.p1_m - l.p0_m).norm();
  l.cov_p0_m2 = randomMatrix(rng) * 1e-6;
  l.cov_p1_m2 = randomMatrix(rng) * 1e308;
  l.type = int(rng() % 3);
  l.support_px = int(rng() % 900);
  return l;
}

Map randomMap(int models, uint32_t seed = 7) {
  std::mt19937 rng(seed);
  Map map;
  map.camera = {320, 240, 262.5 + 1e-9, 263.0 / 3, 159.75, 119.25};
  map.descriptor = "HSV16S";
  map.source = "/data/7-scenes/chess/seq-01";
  map.poses_known = false;  // not the default, so a reader that drops it fails
  map.params = {
      {"planes.min_pixels", 300}, {"lines.min_length_m", 0.1}, {"descriptors.max_samples", -1e-300}};
  for (int m = 0; m < models; ++m) {
    LocalModel lm;
    lm.id = m;
    lm.name = "frame-" + std::to_string(57 + 10 * m);
    lm.T_map_model = randomPose(rng);
    for (int s = 0; s <= m; ++s) {
      lm.source_frames.push_back("frame-" + std::to_string(57 + 10 * m + s));
      lm.T_model_source.push_back(s == 0 ? Eigen::Isometry3d::Identity() : randomPose(rng));
    }
    lm.notes = m == 1 ? "Küche – Fenster links\nzweite Zeile ✓" : "";
    if (m == 0) lm.gravity = Eigen::Vector3d(0.1, 0.9, 0.3).normalized();
    for (int k = 0; k < 2 + m; ++k) lm.surfaces.push_back(randomSurface(rng));
    lm.surfaces.back().descriptor = {};  // a surface without a histogram
    for (int k = 0; k < 1 + 2 * m; ++k) lm.lines.push_back(randomLine(rng));
    map.models.push_back(std::move(lm));
  }
  return map;
}

// One model, one surface, one line, one source: small enough to cut at every byte.
Map smallMap() {
  Map map = randomMap(1, 3);
  map.models[0].surfaces.resize(1);
  map.models[0].lines.resize(1);
  map.models[0].surfaces[0].descriptor = {{2, 5, 40}, {0.25f, 0.5f, 0.25f}, 12};
  return map;
}

// ------------------------------------------------------------ comparison

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <typename A>
::testing::AssertionResult sameBitsAll(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<A>& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!sameBits(a.derived().data()[i], b.derived().data()[i]))
      return ::testing::AssertionFailure()
             << "coefficient " << i << ": " << a.derived().data()[i] << " vs " << b.derived().data()[i];
  return ::testing::AssertionSuccess();
}

void expectSameSurface(const ModelSurface& a, const ModelSurface& b) {
  EXPECT_TRUE(sameBitsAll(a.n, b.n));
  EXPECT_TRUE(sameBits(a.rho_m, b.rho_m));
  EXPECT_TRUE(sameBitsAll(a.centroid_m, b.centroid_m));
  EXPECT_TRUE(sameBitsAll(a.R_model_surface, b.R_model_surface));
  EXPECT_TRUE(sameBitsAll(a.cov_s1_s2_rho, b.cov_s1_s2_rho));
  EXPECT_TRUE(sameBitsAll(a.extent_m, b.extent_m));
  EXPECT_EQ(a.pixel_count, b.pixel_count);
  EXPECT_TRUE(sameBits(a.area_m2, b.area_m2));
  EXPECT_TRUE(sameBits(a.informativeness, b.informativeness));
  EXPECT_EQ(a.descriptor.cells, b.descriptor.cells);
  ASSERT_EQ(a.descriptor.weights.size(), b.descriptor.weights.size());
  for (size_t i = 0; i < a.descriptor.weights.size(); ++i)
    EXPECT_EQ(0, std::memcmp(&a.descriptor.weights[i], &b.descriptor.weights[i], sizeof(float))) << "weight " << i;
  EXPECT_EQ(a.descriptor.samples, b.descriptor.samples);
  ASSERT_EQ(a.samples_m.size(), b.samples_m.size());
  for (size_t i = 0; i < a.samples_m.size(); ++i)
    EXPECT_EQ(0, std::memcmp(a.samples_m[i].data(), b.samples_m[i].data(), 3 * sizeof(float))) << "sample " << i;
}

void expectSameLine(const ModelLine& a, const ModelLine& b) {
  EXPECT_TRUE(sameBitsAll(a.p0_m, b.p0_m));
  EXPECT_TRUE(sameBitsAll(a.p1_m, b.p1_m));
  EXPECT_TRUE(sameBitsAll(a.direction, b.direction));
  EXPECT_TRUE(sameBits(a.length_m, b.length_m));
  EXPECT_TRUE(sameBitsAll(a.cov_p0_m2, b.cov_p0_m2));
  EXPECT_TRUE(sameBitsAll(a.cov_p1_m2, b.cov_p1_m2));
  EXPECT_EQ(a.type, b.type);
  EXPECT_EQ(a.support_px, b.support_px);
}

void expectSameMap(const Map& a, const Map& b) {
  EXPECT_EQ(a.camera.width, b.camera.width);
  EXPECT_EQ(a.camera.height, b.camera.height);
  EXPECT_TRUE(sameBits(a.camera.fx, b.camera.fx));
  EXPECT_TRUE(sameBits(a.camera.fy, b.camera.fy));
  EXPECT_TRUE(sameBits(a.camera.cx, b.camera.cx));
  EXPECT_TRUE(sameBits(a.camera.cy, b.camera.cy));
  EXPECT_EQ(a.descriptor, b.descriptor);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.poses_known, b.poses_known);
  ASSERT_EQ(a.params.size(), b.params.size());
  for (size_t i = 0; i < a.params.size(); ++i) {
    EXPECT_EQ(a.params[i].first, b.params[i].first);
    EXPECT_TRUE(sameBits(a.params[i].second, b.params[i].second)) << a.params[i].first;
  }
  ASSERT_EQ(a.models.size(), b.models.size());
  for (size_t m = 0; m < a.models.size(); ++m) {
    SCOPED_TRACE("local model " + std::to_string(m));
    const LocalModel &x = a.models[m], &y = b.models[m];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.name, y.name);
    EXPECT_TRUE(sameBitsAll(x.T_map_model.matrix(), y.T_map_model.matrix()));
    EXPECT_EQ(x.source_frames, y.source_frames);
    ASSERT_EQ(x.T_model_source.size(), y.T_model_source.size());
    for (size_t s = 0; s < x.T_model_source.size(); ++s)
      EXPECT_TRUE(sameBitsAll(x.T_model_source[s].matrix(), y.T_model_source[s].matrix())) << "source " << s;
    EXPECT_EQ(x.notes, y.notes);
    EXPECT_TRUE(sameBitsAll(x.gravity, y.gravity));
    ASSERT_EQ(x.surfaces.size(), y.surfaces.size());
    for (size_t k = 0; k < x.surfaces.size(); ++k) {
      SCOPED_TRACE("surface " + std::to_string(k));
      expectSameSurface(x.surfaces[k], y.surfaces[k]);
    }
    ASSERT_EQ(x.lines.size(), y.lines.size());
    for (size_t k = 0; k < x.lines.size(); ++k) {
      SCOPED_TRACE("line " + std::to_string(k));
      expectSameLine(x.lines[k], y.lines[k]);
    }
  }
}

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
  EXPECT_EQ(encode(map).size() - with_surface, format::kLineBytes);
  map.descriptor = "RGB8";
  map.models[0].surfaces[0].descriptor = {{1}, {1.f}, 1};
  EXPECT_EQ(encode(map).size() - (with_surface + format::kLineBytes + 4), format::kCellBytes);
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
                     "test.fmap: map format version 7 is newer than this Facet reads (1); rebuild the map or "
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
  map.models[0].surfaces.clear();
  map.models[0].lines.clear();
  const std::string bytes = encode(map);
  // With no surfaces and no lines the model ends with their two u32 counts.
  std::string huge = bytes;
  putU32(&huge, huge.size() - 8, 4000000000u);
  EXPECT_INPUT_ERROR(decode(resealed(huge)),
                     "corrupt: local model 0 has 4000000000 surfaces, more than the 4 bytes left can hold");
  huge = bytes;
  putU32(&huge, huge.size() - 4, 0xFFFFFFFFu);
  EXPECT_INPUT_ERROR(decode(resealed(huge)), "corrupt: local model 0 has 4294967295 lines");
  // The annotation ("") is the string before the gravity (3 f64) and them.
  huge = bytes;
  putU32(&huge, huge.size() - 8 - 24 - 4, 1u << 31);
  EXPECT_INPUT_ERROR(decode(resealed(huge)),
                     "corrupt: local model 0: annotation of 2147483648 bytes, but only 32 bytes are left");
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
      {"id", [](Map* m) { m->models[1].id = 0; }, "local model 1: id 0 is not its index"},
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
  bad.models[1].id = 5;
  EXPECT_INPUT_ERROR(saveMap(bad, path), path.string() + ": cannot save an invalid map: local model 1: id 5");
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
  const std::string valid = encode(small);
  test::writeText(dir / "small.fmap", valid);
  test::writeText(dir / "truncated.fmap", valid.substr(0, valid.size() / 2));
  test::writeText(dir / "empty_map.fmap", encode(Map{}));
  Map bad = small;
  bad.models[0].surfaces[0].descriptor.cells = {5, 2, 40};
  test::writeText(dir / "unsorted_cells.fmap", format::encodeMapUnchecked(bad));
}

}  // namespace
}  // namespace facet::maps
