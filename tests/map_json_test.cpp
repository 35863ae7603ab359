// The map JSON (maps/map_json.h, schema maps/map_json_schema.md): every
// field round-trips bit-exactly through text, streams and paths; unicode
// survives; broken, foreign and newer documents and impossible values give
// one InputError naming the JSON location; JSON -> binary map -> JSON is the
// same text; base64 follows RFC 4648.
#include "maps/map_json.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "core/error.h"
#include "core/recognition/map_builder.h"
#include "core/recording.h"
#include "maps/base64.h"
#include "maps/map_file.h"
#include "map_json_test_support.h"
#include "test_support.h"

namespace facet::maps {
namespace {

namespace fs = std::filesystem;
using recognition::Map;
using test::TempDir;
using namespace test::map_json;

// ------------------------------------------------------------ base64

TEST(Base64, Rfc4648TestVectors) {
  const std::pair<const char*, const char*> vectors[] = {{"", ""},         {"f", "Zg=="},         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"},  {"foob", "Zm9vYg=="},  {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, coded] : vectors) {
    const std::vector<uint8_t> bytes(plain, plain + std::strlen(plain));
    EXPECT_EQ(encodeBase64(bytes), coded);
    std::vector<uint8_t> back;
    std::string problem;
    ASSERT_TRUE(decodeBase64(coded, &back, &problem)) << coded << ": " << problem;
    EXPECT_EQ(back, bytes) << coded;
  }
}

TEST(Base64, EveryByteValueAndLengthRoundTrips) {
  std::vector<uint8_t> all;
  for (int i = 0; i < 256; ++i) all.push_back(uint8_t(255 - i));
  for (size_t n = 0; n <= all.size(); n += 1 + n / 8) {
    const std::vector<uint8_t> bytes(all.begin(), all.begin() + long(n));
    std::vector<uint8_t> back;
    std::string problem;
    ASSERT_TRUE(decodeBase64(encodeBase64(bytes), &back, &problem)) << n << ": " << problem;
    EXPECT_EQ(back, bytes);
  }
  EXPECT_EQ(encodeBase64({0xFB, 0xFF}), "+/8=") << "the standard alphabet, not the URL-safe one";
}

TEST(Base64, RejectsNonCanonicalText) {
  const std::pair<const char*, const char*> bad[] = {
      {"Zg=", "not a multiple of 4"},     {"Zm9v\nYmFy", "not a multiple of 4"}, {"Zm9vYmF\n", "byte 0x0A at offset 7"},
      {"Zm*v", "character '*' at offset 2 is not base64"}, {"Zg=a", "'=' at offset 2 is padding before the end"},
      {"Z===", "offset 1"},               {"Zh==", "not zero"},                  {"Zm9=", "not zero"},
      {"Zm8=Zm8=", "offset 3"},           {"Zm-_", "'-' at offset 2"}};
  for (const auto& [text, why] : bad) {
    std::vector<uint8_t> out;
    std::string problem;
    EXPECT_FALSE(decodeBase64(text, &out, &problem)) << text;
    EXPECT_NE(problem.find(why), std::string::npos) << text << ": " << problem;
  }
}

// ------------------------------------------------------------ numbers

// The premise of losslessness: nlohmann writes each double as text that
// reads back to the same bits (and each float's double, so the float too).
TEST(MapJsonNumbers, DoublesAndFloatsRoundTripBitExactly) {
  std::mt19937_64 rng(5);
  std::vector<double> values = {0.0,  -0.0, 0.1, 1.0 / 3, 4.9406564584124654e-324, std::numeric_limits<double>::min(),
                                std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(), 300.0,
                                1e23, 9007199254740993.0, 2.2250738585072009e-308};
  while (values.size() < 200000) {
    const uint64_t bits = rng();
    double d;
    std::memcpy(&d, &bits, 8);
    if (std::isfinite(d)) values.push_back(d);
  }
  for (double d : values) {
    const std::string text = nlohmann::ordered_json(d).dump();
    const nlohmann::ordered_json back = nlohmann::ordered_json::parse(text);
    ASSERT_TRUE(back.is_number_float()) << text << " must read as a float, not an integer";
    ASSERT_TRUE(sameBits(back.get<double>(), d)) << text;
    const float f = float(d);  // a float (finite or not) from the same bits' neighbourhood
    if (!std::isfinite(f)) continue;
    const double fd = nlohmann::ordered_json::parse(nlohmann::ordered_json(double(f)).dump()).get<double>();
    ASSERT_EQ(0, std::memcmp(&f, &static_cast<const float&>(float(fd)), 4)) << f;
  }
}

// Floats are written as their shortest decimal (0.1f as 0.1): each must
// still come back as the same float, subnormals, -0 and the extremes too.
TEST(MapJsonNumbers, FloatsRoundTripThroughTheirShortestText) {
  std::mt19937 rng(9);
  Map map = fullMap(1);
  std::vector<Eigen::Vector3f>& points = map.models[0].surfaces[0].outline_m;
  points = {{0.1f, -0.0f, 1.f / 3}, {std::numeric_limits<float>::max(), std::numeric_limits<float>::min(),
                                     std::numeric_limits<float>::denorm_min()}};
  while (points.size() < 100000) {
    float v[3];
    for (float& x : v) {
      do {
        const uint32_t bits = rng();
        std::memcpy(&x, &bits, 4);
      } while (!std::isfinite(x));
    }
    points.emplace_back(v[0], v[1], v[2]);
  }
  const std::string text = mapToJson(map);
  EXPECT_NE(text.find("[[0.1,-0.0,0.3333333"), std::string::npos) << "shortest float text";
  expectSameMap(map, fromJson(text));
}

// ------------------------------------------------------------ round trips

TEST(MapJson, RoundTripsEveryFieldBitExactly) {
  const Map map = fullMap(3);
  const std::string text = mapToJson(map, "test.json");
  const Map back = fromJson(text);
  expectSameMap(map, back);
  EXPECT_EQ(mapToJson(back), text) << "an imported map exports to the same text";
  EXPECT_EQ(text.back(), '\n');
}

TEST(MapJson, RoundTripsThroughAStreamAndAPath) {
  const Map map = fullMap(2, 11);
  std::stringstream s;
  writeMapJson(map, s, "stream");
  expectSameMap(map, readMapJson(s, "stream"));

  TempDir dir;
  exportMapJson(map, dir / "chess.json");
  EXPECT_FALSE(fs::exists(dir / "chess.json.tmp"));
  expectSameMap(map, importMapJson(dir / "chess.json"));
}

TEST(MapJson, EmptyMapRoundTrips) {
  const Map empty;
  const Map back = fromJson(mapToJson(empty));
  expectSameMap(empty, back);
  EXPECT_TRUE(back.models.empty());
}

TEST(MapJson, OptionalFieldsTakeTheirDefaults) {
  const Map map = fromJson(R"({"format": "facet-map", "version": 1,
    "camera": {"width": 640, "height": 480, "fx": 525, "fy": 525, "cx": 319.5, "cy": 239.5},
    "models": [{"id": 0, "T_map_model": {"R": [[1,0,0],[0,1,0],[0,0,1]], "t": [0,0,0]},
                "surfaces": [{"n": [0,0,-1], "rho_m": -2, "centroid_m": [0,0,2],
                              "R_model_surface": [[1,0,0],[0,-1,0],[0,0,-1]],
                              "cov_s1_s2_rho": [[1e-4,0,0],[0,1e-4,0],[0,0,1e-4]],
                              "extent_m": [-1,1,-1,1], "pixel_count": 900, "area_m2": 4,
                              "informativeness": 0.5}]}]})");
  expectSameMap(map, [] {
    Map m;
    m.models.emplace_back();
    recognition::ModelSurface s;
    s.n = {0, 0, -1}, s.rho_m = -2, s.centroid_m = {0, 0, 2};
    s.R_model_surface.diagonal() << 1, -1, -1;
    s.cov_s1_s2_rho = Eigen::Matrix3d::Identity() * 1e-4;
    s.extent_m = {-1, 1, -1, 1}, s.pixel_count = 900, s.area_m2 = 4, s.informativeness = 0.5;
    m.models[0].surfaces.push_back(s);
    return m;
  }());
}

// The example in the schema document is a valid map, and what the document
// says of it holds.
TEST(MapJson, TheSchemaDocumentsExampleImports) {
  std::ifstream doc(test::sourceDir() / "maps/map_json_schema.md");
  ASSERT_TRUE(doc) << "maps/map_json_schema.md";
  const std::string md((std::istreambuf_iterator<char>(doc)), std::istreambuf_iterator<char>());
  const size_t begin = md.find("```json\n");
  ASSERT_NE(begin, std::string::npos);
  const size_t end = md.find("```", begin + 8);
  const std::string example = md.substr(begin + 8, end - begin - 8);
  const Map map = fromJson(example, "map_json_schema.md");
  ASSERT_EQ(map.models.size(), 1u);
  EXPECT_EQ(map.models[0].surfaces[0].label, "wall");
  EXPECT_EQ(mapToJson(map), example) << "the example is written as the writer writes";
}

TEST(MapJson, UnicodeAndControlCharactersSurvive) {
  Map map = fullMap(1);
  const std::string notes = std::string("Küche – Fenster links\n\"zweite\" Zeile\t✓ 🏠 \\ ") + '\0' + " nach NUL";
  map.models[0].notes = notes;
  map.models[0].tags = {"Flur", "😀", "two words"};
  map.models[0].surfaces[0].label = "Tür (geschlossen)\r\n";
  map.source = "/daten/Größe/ß";
  const std::string text = mapToJson(map);
  EXPECT_NE(text.find("🏠"), std::string::npos) << "UTF-8 is written as is, not \\u-escaped";
  EXPECT_NE(text.find("\\u0000"), std::string::npos);
  const Map back = fromJson(text);
  EXPECT_EQ(back.models[0].notes, notes);
  EXPECT_EQ(back.models[0].tags, map.models[0].tags);
  EXPECT_EQ(back.models[0].surfaces[0].label, map.models[0].surfaces[0].label);
  EXPECT_EQ(back.source, map.source);
  // Escapes a converter may write instead of raw UTF-8: \u with a surrogate pair.
  std::string escaped = text;
  const size_t at = escaped.find("🏠");
  escaped.replace(at, std::strlen("🏠"), "\\ud83c\\udfe0");
  EXPECT_EQ(fromJson(escaped).models[0].notes, notes);
}

TEST(MapJson, ParametersKeepTheirOrder) {
  Map map = fullMap(0);
  map.params = {{"z.last", 1}, {"a.first", 2}, {"m.middle", -0.0}};
  expectSameMap(map, fromJson(mapToJson(map)));
}

TEST(MapJson, LayoutIsReadable) {
  const std::string text = mapToJson(fullMap(1));
  EXPECT_EQ(text.rfind("{\n  \"format\": \"facet-map\",\n  \"version\": 1,\n", 0), 0u) << text.substr(0, 80);
  EXPECT_NE(text.find("\"T_map_model\": {\"R\":[["), std::string::npos) << "a pose on one line";
  EXPECT_NE(text.find("\"n\": ["), std::string::npos);
  EXPECT_NE(text.find("\"pixel_count\": "), std::string::npos);
}

// What the binary map file carries survives JSON -> .fmap -> JSON unchanged.
TEST(MapJson, JsonToBinaryToJsonIsTheSameText) {
  const Map map = binaryRepresentable(fullMap(3));
  const std::string json = mapToJson(map);
  std::stringstream binary;
  writeMap(fromJson(json), binary, "binary");
  EXPECT_EQ(mapToJson(readMap(binary, "binary")), json);
}

// ------------------------------------------------------------ errors

// Editing one field of a valid document: the error names the field.
struct Edit {
  const char* what;
  std::function<void(nlohmann::ordered_json&)> edit;
  std::string message;  // the whole InputError::what()
};

TEST(MapJsonErrors, EachProblemSaysWhereAndWhat) {
  using J = nlohmann::ordered_json;
  const std::vector<Edit> edits = {
      {"format", [](J& j) { j["format"] = "facet-features"; },
       R"(m.json: format: expected "facet-map", got "facet-features" (not a Facet map))"},
      {"format missing", [](J& j) { j.erase("format"); }, R"(m.json: missing field "format")"},
      {"newer version", [](J& j) { j["version"] = 2; },
       "m.json: version: map JSON version 2 is newer than this Facet reads (1); update Facet"},
      {"version 0", [](J& j) { j["version"] = 0; }, "m.json: version: 0 does not exist (versions start at 1)"},
      {"version text", [](J& j) { j["version"] = "1"; },
       "m.json: version: expected a whole number, got a string"},
      {"unknown top field", [](J& j) { j["colour"] = 1; },
       R"(m.json: unknown field "colour" (known: format, version, camera, descriptor, source, poses_known, params, models))"},
      {"missing models", [](J& j) { j.erase("models"); }, R"(m.json: missing field "models")"},
      {"camera type", [](J& j) { j["camera"]["fx"] = "525"; }, "m.json: camera.fx: expected a number, got a string"},
      {"camera fraction", [](J& j) { j["camera"]["width"] = 640.5; },
       "m.json: camera.width: expected a whole number from -2147483648 to 2147483647, got 640.5"},
      {"params", [](J& j) { j["params"]["planes.min_pixels"] = true; },
       R"(m.json: params["planes.min_pixels"]: expected a number, got true)"},
      {"vector length", [](J& j) { j["models"][1]["surfaces"][2]["n"].erase(2); },
       "m.json: models[1].surfaces[2].n: expected 3 numbers, got 2"},
      {"vector element", [](J& j) { j["models"][1]["surfaces"][2]["n"][1] = nullptr; },
       "m.json: models[1].surfaces[2].n[1]: expected a number, got null"},
      {"matrix rows", [](J& j) { j["models"][0]["lines"][0]["cov_p1_m2"][2] = J::array({1, 2}); },
       "m.json: models[0].lines[0].cov_p1_m2[2]: expected 3 numbers, got 2"},
      {"pose", [](J& j) { j["models"][0]["T_map_model"] = J::array(); },
       "m.json: models[0].T_map_model: expected an object, got an array of 0"},
      {"pose member", [](J& j) { j["models"][0]["T_map_model"].erase("t"); },
       R"(m.json: models[0].T_map_model: missing field "t")"},
      {"missing surface field", [](J& j) { j["models"][0]["surfaces"][1].erase("rho_m"); },
       R"(m.json: models[0].surfaces[1]: missing field "rho_m")"},
      {"unknown model field", [](J& j) { j["models"][2]["lable"] = "x"; },
       R"(m.json: models[2]: unknown field "lable" (known: id, name, T_map_model, sources, notes, tags, edited_utc, gravity, surfaces, lines, thumbnail_jpeg))"},
      {"string type", [](J& j) { j["models"][0]["name"] = 5; }, "m.json: models[0].name: expected a string, got 5"},
      {"tag type", [](J& j) { j["models"][0]["tags"][1] = J::object(); },
       "m.json: models[0].tags[1]: expected a string, got an object"},
      {"bool type", [](J& j) { j["models"][0]["lines"][1]["ignored"] = 1; },
       "m.json: models[0].lines[1].ignored: expected true or false, got 1"},
      {"weights", [](J& j) { j["models"][0]["surfaces"][0]["descriptor"]["weights"].erase(0); },
       "m.json: models[0].surfaces[0].descriptor.weights: expected "},
      {"cell range", [](J& j) { j["models"][0]["surfaces"][0]["descriptor"]["cells"][0] = -1; },
       "m.json: models[0].surfaces[0].descriptor.cells[0]: expected a whole number from 0 to 4294967295, got -1"},
      {"int range", [](J& j) { j["models"][0]["lines"][0]["support_px"] = 1ull << 40; },
       "m.json: models[0].lines[0].support_px: expected a whole number from -2147483648 to 2147483647, got "
       "1099511627776"},
      {"float range", [](J& j) { j["models"][0]["surfaces"][0]["mean_rgb"][0] = 1e39; },
       "m.json: models[0].surfaces[0].mean_rgb[0]: 1e+39 is beyond the range of a 32-bit float (3.4e38)"},
      {"triangle", [](J& j) { j["models"][0]["surfaces"][0]["outline_triangles"][0] = J::array({0, 1}); },
       "m.json: models[0].surfaces[0].outline_triangles[0]: expected 3 vertex indices, got 2"},
      {"source", [](J& j) { j["models"][1]["sources"][1].erase("frame"); },
       R"(m.json: models[1].sources[1]: missing field "frame")"},
      {"base64", [](J& j) { j["models"][0]["thumbnail_jpeg"] = "/9j/4B=="; },
       "m.json: models[0].thumbnail_jpeg: not base64: the bits after the last byte are not zero (not canonical "
       "base64)"},
      // Values checkMap() rejects, as the binary reader does.
      {"normal", [](J& j) { j["models"][0]["surfaces"][0]["n"] = J::array({0.0, 0.0, 2.0}); },
       "m.json: invalid map: local model 0 surface 0: normal (0, 0, 2) is not a finite unit vector"},
      {"line type", [](J& j) { j["models"][0]["lines"][0]["type"] = 9; },
       "m.json: invalid map: local model 0 line 0: line type 9 is unknown (0-2); a newer Facet may know it"},
      {"descriptor", [](J& j) { j["descriptor"] = "nope"; }, "m.json: invalid map: "},
      {"camera values", [](J& j) { j["camera"]["width"] = 0; }, "m.json: invalid map: the camera: "},
      {"pose values", [](J& j) { j["models"][0]["T_map_model"]["R"][0][0] = 2.0; },
       "m.json: invalid map: local model 0: T_map_model is not rigid (its rotation is not a rotation)"},
      {"triangle index", [](J& j) { j["models"][0]["surfaces"][0]["outline_triangles"][0][2] = 99; },
       "m.json: invalid map: local model 0 surface 0: outline triangle corner 2 is vertex 99 of 4"},
  };
  const J valid = J::parse(mapToJson(fullMap(3)));
  for (const Edit& e : edits) {
    SCOPED_TRACE(e.what);
    J j = valid;
    e.edit(j);
    try {
      fromJson(j.dump(), "m.json");
      ADD_FAILURE() << "accepted";
    } catch (const InputError& err) {
      const std::string msg = err.what();
      EXPECT_EQ(msg.substr(0, e.message.size()), e.message);
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
      EXPECT_EQ(err.where(), "m.json");
    }
  }
}

TEST(MapJsonErrors, DoubleOverflowIsRejected) {
  std::string text = mapToJson(fullMap(1));
  const std::string key = "\"rho_m\": ";
  const size_t at = text.find(key) + key.size();
  text.replace(at, text.find(',', at) - at, "-1e400");
  // nlohmann's parser stops there and gives no position; the message quotes the literal.
  EXPECT_INPUT_ERROR(fromJson(text, "m.json"),
                     "m.json: not valid JSON for a map: number overflow parsing '-1e400' (beyond the range of a double, "
                     "1.8e308)");
}

TEST(MapJsonErrors, NotJsonGivesTheBytePosition) {
  EXPECT_INPUT_ERROR(fromJson("", "m.json"), "m.json: not valid JSON at byte 1, line 1, column 1: ",
                     "unexpected end of input");
  EXPECT_INPUT_ERROR(fromJson("{\"format\": tru}", "m.json"), "not valid JSON at byte 15, line 1, column 15");
  EXPECT_INPUT_ERROR(fromJson(mapToJson(Map{}) + "x", "m.json"), "m.json: not valid JSON at byte");
  EXPECT_INPUT_ERROR(fromJson("{\"format\": \"\xff\"}", "m.json"), "not valid JSON", "UTF-8");
  EXPECT_INPUT_ERROR(fromJson("[1, 2]", "m.json"), "m.json: expected a JSON object at the top level, got an array of 2");
  EXPECT_INPUT_ERROR(fromJson("{\"version\": 1}", "m.json"), "m.json: missing field \"format\"");
}

TEST(MapJsonErrors, EveryPrefixThrowsInputError) {
  const std::string text = mapToJson(smallMap());
  for (size_t n = 0; n < text.size(); ++n) {
    bool threw = false;
    try {
      fromJson(text.substr(0, n));
    } catch (const InputError&) {
      threw = true;
    }
    // The whitespace-only tail may go; the closing brace may not.
    if (text.find_first_not_of(" \n", n) != std::string::npos) {
      ASSERT_TRUE(threw) << "prefix of " << n << " bytes";
    }
  }
}

TEST(MapJsonErrors, StreamExceptionsStillGiveInputError) {
  std::istringstream in("{\"format\": 1");
  in.exceptions(std::ios::failbit | std::ios::badbit | std::ios::eofbit);
  EXPECT_INPUT_ERROR(readMapJson(in, "s.json"), "s.json: not valid JSON");
  std::istringstream ok(mapToJson(fullMap(1)));
  ok.exceptions(std::ios::failbit | std::ios::badbit);
  EXPECT_EQ(readMapJson(ok, "s.json").models.size(), 1u);
}

TEST(MapJsonErrors, ExportRefusesWhatImportWouldReject) {
  Map map = fullMap(2);
  map.models[1].surfaces[0].n *= 2;
  EXPECT_INPUT_ERROR(mapToJson(map, "out.json"), "out.json: cannot export an invalid map: local model 1 surface 0");
  map = fullMap(1);
  map.models[0].notes = "caf\xe9";  // Latin-1, not UTF-8
  EXPECT_INPUT_ERROR(mapToJson(map, "out.json"), "out.json: cannot export: ", "not UTF-8");
  map = fullMap(1);
  map.models[0].surfaces[0].outline_triangles.pop_back();
  EXPECT_INPUT_ERROR(mapToJson(map, "out.json"), "not a multiple of 3");
  std::ostringstream closed;
  closed.setstate(std::ios::badbit);
  EXPECT_INPUT_ERROR(writeMapJson(fullMap(1), closed, "out.json"), "out.json: write failed");
}

TEST(MapJsonPaths, ErrorsNameThePath) {
  TempDir dir;
  EXPECT_INPUT_ERROR(importMapJson(dir / "missing.json"), "missing.json: no such file");
  EXPECT_INPUT_ERROR(importMapJson(dir.path()), "is a folder");
  EXPECT_INPUT_ERROR(exportMapJson(fullMap(1), dir / "no" / "such" / "m.json"), "m.json");
  test::writeText(dir / "bad.json", "{\"format\": \"facet-map\", \"version\": 7}");
  EXPECT_INPUT_ERROR(importMapJson(dir / "bad.json"), (dir / "bad.json").string() + ": version: map JSON version 7");
}

// ------------------------------------------------------------ real data

// A map built from two 7-Scenes frames (real outlines, colours, thumbnails).
TEST(MapJsonRealData, BuiltMapRoundTrips) {
  const fs::path dir = test::kitchenDir();
  FACET_SKIP_WITHOUT_DATA(dir);
  const auto rec = openRecording(dir, test::kitchenOptions());
  recognition::MapBuildOptions mo;
  mo.selection = "list";
  mo.frames = {0, 57};
  mo.fuse_radius_m = 0;
  const Map map = recognition::buildMap(*rec, recognition::frameProcessorOptionsFromParams(ParamSet{}, "HSV16S"), mo);
  ASSERT_EQ(map.models.size(), 2u);
  ASSERT_FALSE(map.models[0].thumbnail_jpeg.empty());
  ASSERT_FALSE(map.models[0].surfaces.empty());
  EXPECT_FALSE(map.models[0].surfaces[0].outline_m.empty());
  const std::string text = mapToJson(map);
  expectSameMap(map, fromJson(text));
  std::stringstream binary;
  writeMap(fromJson(mapToJson(binaryRepresentable(map))), binary);
  EXPECT_EQ(mapToJson(readMap(binary)), mapToJson(binaryRepresentable(map)));
}

// ------------------------------------------------------------ speed, seeds

// Not a timed assertion: run with --gtest_also_run_disabled_tests to print it.
TEST(MapJsonSpeed, DISABLED_ThousandLocalModels) {
  const Map map = realisticMap(1000);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string text = mapToJson(map);
  const auto t1 = std::chrono::steady_clock::now();
  const Map back = fromJson(text);
  const auto t2 = std::chrono::steady_clock::now();
  std::stringstream binary;
  writeMap(map, binary);
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  std::printf("1000 local models (%zu surfaces, %zu lines each): JSON %.1f MB (binary %.1f MB), export %.0f ms, "
              "import %.0f ms\n",
              map.models[0].surfaces.size(), map.models[0].lines.size(), text.size() / 1e6, binary.str().size() / 1e6,
              ms(t0, t1), ms(t1, t2));
  EXPECT_EQ(back.models.size(), 1000u);
}

// Writes the seed corpus of tests/fuzz/fuzz_map_json.cpp into FACET_SEED_DIR.
TEST(MapJsonSeeds, DISABLED_WriteFuzzSeeds) {
  const char* out = std::getenv("FACET_SEED_DIR");
  if (!out) GTEST_SKIP() << "set FACET_SEED_DIR";
  const fs::path dir(out);
  test::writeText(dir / "empty_map.json", mapToJson(Map{}));
  test::writeText(dir / "small.json", mapToJson(smallMap()));
  std::string broken = mapToJson(smallMap());
  test::writeText(dir / "truncated.json", broken.substr(0, broken.size() / 2));
  const size_t n = broken.find("\"n\": [") + 6;
  test::writeText(dir / "bad_normal.json", broken.replace(n, 1, "7"));
}

}  // namespace
}  // namespace facet::maps
