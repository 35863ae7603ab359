// Place recognition (core/recognition) on the small synthetic building of
// `facet synth bench` (generated once per binary): the recogniser's
// subsets, the place prior, flagged features, explanations, bad input, and
// the choice of map frames. Local-model geometry: local_model_test.cpp;
// 7-Scenes: recognition_7scenes_test.cpp.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/keyframes.h"
#include "core/params.h"
#include "core/recognition/explain.h"
#include "core/recognition/local_model.h"
#include "core/recognition/map_builder.h"
#include "core/recognition/model_builder.h"
#include "core/recognition/recognizer.h"
#include "core/recording.h"
#include "core/synth/dataset.h"
#include "recognition_support.h"
#include "test_support.h"

namespace facet {
namespace {

namespace fs = std::filesystem;
using namespace recognition;
using namespace rtest;

// ------------------------------------------------------------ the synthetic building

struct MapFrame {
  int place = -1, room = -1, yaw_index = -1;
};

std::map<int, MapFrame> readFramesTxt(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::map<int, MapFrame> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double t;
    int frame;
    MapFrame m;
    if (!(s >> t >> frame >> m.place >> m.room >> m.yaw_index)) throw std::runtime_error("bad line in frames.txt: " + line);
    out[frame] = m;
  }
  return out;
}

struct Query {
  std::string subset, recording;
  int frame = 0, map_place = -1;
};

// The small benchmark's folder, shared by the processes ctest starts (one
// per test) of this very binary: keyed by the executable's size and time, so
// a rebuilt generator never meets old data. Written into a temporary folder
// and renamed, so concurrent processes see it whole or not at all; older
// copies are removed.
fs::path sharedBenchDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const std::string stamp =
      ec ? std::string("nostamp")
         : std::to_string(fs::file_size(exe)) + "-" +
               std::to_string(fs::last_write_time(exe).time_since_epoch().count());
  const std::string prefix = "facet-recognition-test-";
  const fs::path dir = fs::temp_directory_path() / (prefix + stamp);
  if (fs::exists(dir / "manifest.json")) return dir;
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && name.find(stamp) == std::string::npos) fs::remove_all(e.path(), ec);
  }
  std::string tmpl = (fs::temp_directory_path() / (prefix + stamp + ".tmp-XXXXXX")).string();
  if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  synth::BenchOptions bo;
  bo.size = "small";
  synth::writeBenchmark(tmpl, bo);
  fs::rename(tmpl, dir, ec);
  if (ec) fs::remove_all(tmpl, ec);  // another process was first: use its copy
  return dir;
}

// The small benchmark and the map built from it, once per process.
struct SynthBench {
  struct Dir {
    fs::path p;
    const fs::path& path() const { return p; }
  } tmp;
  std::unique_ptr<Recording> map_rec;
  std::map<int, MapFrame> map_frames;     // frame index -> place
  std::map<std::string, int> frame_of;    // map frame name -> index
  std::vector<Query> queries;
  std::map<std::string, std::unique_ptr<Recording>> query_recs;
  FrameProcessorOptions processing = frameProcessorOptionsFromParams(ParamSet{}, "HSV16S");
  MapBuildOptions map_options;
  Map map;
  double generate_s = 0, build_s = 0;

  SynthBench() {
    auto t0 = std::chrono::steady_clock::now();
    tmp.p = sharedBenchDir();
    auto t1 = std::chrono::steady_clock::now();
    generate_s = std::chrono::duration<double>(t1 - t0).count();
    map_rec = openRecording(tmp.path() / "map");
    map_frames = readFramesTxt(tmp.path() / "map" / "frames.txt");
    for (size_t i = 0; i < map_rec->size(); ++i) frame_of[map_rec->info(i).name] = int(i);
    std::ifstream in(tmp.path() / "manifest.json");
    const nlohmann::json m = nlohmann::json::parse(in);
    for (const auto& q : m.at("queries")) {
      Query x;
      x.subset = q.at("subset").get<std::string>();
      x.recording = q.at("recording").get<std::string>();
      x.frame = q.at("frame").get<int>();
      x.map_place = q.at("map_place").get<int>();
      queries.push_back(x);
      auto& r = query_recs[x.recording];
      if (!r) r = openRecording(tmp.path() / x.recording);
    }
    map_options.threads = 2;
    map = buildMap(*map_rec, processing, map_options);
    build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  }
  const Recording& rec(const Query& q) const { return *query_recs.at(q.recording); }
  std::vector<Query> subset(const std::string& name) const {
    std::vector<Query> out;
    for (const auto& q : queries)
      if (q.subset == name) out.push_back(q);
    return out;
  }
  // The place of a local model's reference frame.
  int placeOf(const LocalModel& m) const {
    auto f = frame_of.find(m.name);
    if (f == frame_of.end()) return -2;
    auto p = map_frames.find(f->second);
    return p == map_frames.end() ? -2 : p->second.place;
  }
};

const SynthBench& bench() {
  static const SynthBench b;
  return b;
}

TEST(SynthRecognition, UnchangedQueriesFindTheirPlaceAndPose) {
  const SynthBench& b = bench();
  ASSERT_GE(b.map.models.size(), 2u);
  ASSERT_EQ(b.frame_of.size(), b.map_rec->size()) << "map frame names are unique";
  EXPECT_TRUE(b.map.poses_known);
  FrameProcessor proc(b.map_rec->calibration(), b.processing);
  const RecognizerOptions o;
  Recognizer rec(b.map, o);
  const std::vector<Query> qs = b.subset("unchanged");
  ASSERT_GE(qs.size(), 5u);
  int correct = 0;
  std::string log;
  for (const Query& q : qs) {
    const Recording& r = b.rec(q);
    const Frame f = r.load(size_t(q.frame));
    ASSERT_TRUE(f.info.T_world_camera.has_value());
    const Eigen::Isometry3d& T_true = *f.info.T_world_camera;
    const LocalModel query = proc.process(f);
    const RecognitionResult res = rec.localize(query);
    checkInvariants(res, b.map, query, o, "unchanged " + f.info.name);
    std::ostringstream line;
    line << "query " << q.frame << " (place " << q.map_place << "): " << res.decision;
    if (res.known) {
      const int place = b.placeOf(b.map.models[size_t(res.model)]);
      const double dt = (res.T_map_query.translation() - T_true.translation()).norm();
      const double dr = rotationDeg(res.T_map_query, T_true);
      line << " -> place " << place << ", error " << dt << " m, " << dr << " deg";
      if (place == q.map_place && dt <= 0.2 && dr <= 10) ++correct;
    }
    log += line.str() + "\n";
  }
  // Today all 7 are recognised (errors of a few cm / a degree); a recogniser
  // answering identity poses or random local models gets none.
  EXPECT_GE(correct, int(qs.size()) - 2) << correct << " of " << qs.size() << " recognised\n" << log;
  std::printf("[          ] unchanged: %d of %zu recognised (generation %.1f s, map %.1f s, %zu models)\n", correct,
              qs.size(), b.generate_s, b.build_s, b.map.models.size());
}

// Gravity restricts the orientation: with the true direction in the map and
// the query the place is still found (with fewer hypotheses); with a query
// gravity that no pose can align (turned 90 deg) nothing is generated.
TEST(SynthRecognition, GravityRestrictsTheOrientation) {
  const SynthBench& b = bench();
  Map map = b.map;
  for (auto& m : map.models) m.gravity = m.T_map_model.linear().transpose() * Eigen::Vector3d(0, 0, -1);
  FrameProcessor proc(b.map_rec->calibration(), b.processing);
  const RecognizerOptions o;
  Recognizer plain(b.map, o), with_gravity(map, o);
  const Query q = b.subset("unchanged").front();
  const Frame f = b.rec(q).load(size_t(q.frame));
  ASSERT_TRUE(f.info.T_world_camera.has_value());
  LocalModel query = proc.process(f);
  const RecognitionResult r0 = plain.localize(query);
  query.gravity = f.info.T_world_camera->linear().transpose() * Eigen::Vector3d(0, 0, -1);
  const RecognitionResult r1 = with_gravity.localize(query);
  checkInvariants(r1, map, query, o, "gravity");
  ASSERT_TRUE(r1.known) << r1.decision;
  EXPECT_EQ(b.placeOf(map.models[size_t(r1.model)]), q.map_place);
  EXPECT_LE((r1.T_map_query.translation() - f.info.T_world_camera->translation()).norm(), 0.2);
  // Every hypothesis generated maps the query's gravity onto its model's
  // within the tolerance (refinement may move it a little); without gravity
  // some do not.
  const double cos_tol = std::cos(2 * o.gravity_tolerance_deg * M_PI / 180);
  auto aligned = [&](const Hypothesis& h) {
    return (h.T_model_query.linear() * query.gravity).dot(map.models[size_t(h.model)].gravity) > cos_tol;
  };
  for (const Hypothesis& h : r1.ranked) EXPECT_TRUE(aligned(h)) << "model " << h.model;
  EXPECT_FALSE(std::all_of(r0.ranked.begin(), r0.ranked.end(), aligned)) << "without gravity nothing restricts";
  // A gravity along the optical axis: no floor or wall keeps its elevation.
  query.gravity = Eigen::Vector3d(0, 0, 1);
  const RecognitionResult r2 = with_gravity.localize(query);
  EXPECT_FALSE(r2.known) << r2.decision;
}

TEST(SynthRecognition, UnknownPlacesAreRejected) {
  const SynthBench& b = bench();
  FrameProcessor proc(b.map_rec->calibration(), b.processing);
  const RecognizerOptions o;
  RecognizerOptions never = o;
  never.place_radius_m = 0, never.place_angle_deg = 0, never.min_score = 1e9;
  Recognizer rec(b.map, o), rec_never(b.map, never);
  const std::vector<Query> unknown = b.subset("unknown");
  ASSERT_GE(unknown.size(), 2u);
  int rejected = 0;
  std::string log;
  for (const Query& q : unknown) {
    ASSERT_LT(q.map_place, 0);
    const Frame f = b.rec(q).load(size_t(q.frame));
    const LocalModel query = proc.process(f);
    const RecognitionResult res = rec.localize(query);
    checkInvariants(res, b.map, query, o, "unknown " + f.info.name);
    if (!res.known) ++rejected;
    log += "query " + std::to_string(q.frame) + ": " + res.decision + "\n";
  }
  EXPECT_GE(2 * rejected, int(unknown.size())) << rejected << " of " << unknown.size() << " rejected\n" << log;
  std::printf("[          ] unknown: %d of %zu rejected\n", rejected, unknown.size());
  // With the place test off and an unreachable threshold nothing is known,
  // and the answer says why.
  for (const Query& q : b.queries) {
    if (q.subset != "unknown" && q.subset != "unchanged") continue;
    const Frame f = b.rec(q).load(size_t(q.frame));
    const LocalModel query = proc.process(f);
    const RecognitionResult res = rec_never.localize(query);
    checkInvariants(res, b.map, query, never, q.subset + " " + f.info.name);
    EXPECT_FALSE(res.known) << q.subset << " " << q.frame;
    EXPECT_NE(res.decision.find("min_score"), std::string::npos) << res.decision;
  }
}

// The place prior: a pose outside every local model's place enters the
// ranking with log prior -place_margin_nats. With margin 0 the ranking is by
// score alone; with a margin no score gap can bridge, the answer is inside
// a place whenever any ranked hypothesis is; the hypotheses themselves (and
// their scores) do not depend on the margin.
TEST(SynthRecognition, APoseOutsideEveryPlaceNeedsTheMarginToWin) {
  const SynthBench& b = bench();
  FrameProcessor proc(b.map_rec->calibration(), b.processing);
  RecognizerOptions by_score, strict;
  by_score.place_margin_nats = 0;
  strict.place_margin_nats = 1e6;
  Recognizer rec_score(b.map, by_score), rec_strict(b.map, strict);
  int outside_first = 0, moved = 0;
  for (const Query& q : b.queries) {
    if (q.subset != "unchanged" && q.subset != "unknown" && q.subset != "both") continue;
    const Frame f = b.rec(q).load(size_t(q.frame));
    const LocalModel query = proc.process(f);
    const RecognitionResult a = rec_score.localize(query), c = rec_strict.localize(query);
    checkInvariants(a, b.map, query, by_score, "margin 0 " + q.subset + " " + f.info.name);
    checkInvariants(c, b.map, query, strict, "strict " + q.subset + " " + f.info.name);
    for (size_t k = 1; k < a.ranked.size(); ++k) EXPECT_GE(a.ranked[k - 1].score, a.ranked[k].score);
    ASSERT_EQ(a.generated, c.generated);
    bool any_inside = false;
    for (const Hypothesis& h : c.ranked) any_inside = any_inside || h.in_place;
    if (!c.ranked.empty()) {
      EXPECT_EQ(c.ranked.front().in_place, any_inside) << q.subset << " " << q.frame;
      if (any_inside) {
        EXPECT_EQ(c.known, c.score >= strict.min_score) << q.subset << " " << q.frame << ": " << c.decision;
      }
    }
    if (!a.ranked.empty() && !a.ranked.front().in_place) {
      ++outside_first;
      EXPECT_FALSE(a.known) << a.decision;
      moved += any_inside;
    }
  }
  std::printf("[          ] %d answers outside every place by score alone, %d of them inside one with the prior\n",
              outside_first, moved);
}

// Features the operator flagged as ignored (a person, a moved chair) take no
// part: no match, seed or free-space contradiction refers to them, the
// indices reported are the local model's own, and a local model with every
// surface flagged is never proposed.
TEST(SynthRecognition, FlaggedFeaturesTakeNoPart) {
  const SynthBench& b = bench();
  FrameProcessor proc(b.map_rec->calibration(), b.processing);
  const RecognizerOptions o;
  Recognizer plain(b.map, o);
  int checked = 0;
  for (const Query& q : b.subset("unchanged")) {
    const Frame f = b.rec(q).load(size_t(q.frame));
    const LocalModel query = proc.process(f);
    const RecognitionResult res = plain.localize(query);
    if (!res.known || res.ranked.empty()) continue;
    const int winner = res.ranked.front().model;
    // Flag every other surface (even indices) and every line of the winner.
    Map flagged = b.map;
    LocalModel& w = flagged.models[size_t(winner)];
    for (size_t j = 0; j < w.surfaces.size(); j += 2) w.surfaces[j].ignored = true;
    for (auto& l : w.lines) l.ignored = true;
    Recognizer rec(flagged, o);
    const RecognitionResult r2 = rec.localize(query);
    checkInvariants(r2, flagged, query, o, "flagged " + f.info.name);
    for (const Hypothesis& h : r2.ranked) {
      if (h.model != winner) continue;
      for (const FeatureMatch& m : h.surfaces)
        if (m.neighbour_model < 0) {
          EXPECT_FALSE(w.surfaces[size_t(m.model)].ignored) << "surface " << m.model;
        }
      EXPECT_TRUE(h.lines.empty()) << "every line of the winner is flagged";
      for (int j : h.seed_model) EXPECT_FALSE(w.surfaces[size_t(j)].ignored) << "seed " << j;
      for (int j : h.contradicted) EXPECT_FALSE(w.surfaces[size_t(j)].ignored) << "contradicted " << j;
    }
    // Every surface flagged: the winner is never proposed.
    for (auto& s : w.surfaces) s.ignored = true;
    Recognizer none(flagged, o);
    const RecognitionResult r3 = none.localize(query);
    for (const Hypothesis& h : r3.ranked) EXPECT_NE(h.model, winner) << f.info.name;
    if (++checked == 3) break;
  }
  EXPECT_EQ(checked, 3) << "three unchanged queries are recognised";
}

// The studio's "why" (core/recognition/explain.h) on CPU, so it runs under
// the sanitizers too: the ground-truth check agrees with the recogniser's
// ranking, a pose scored by explainPose is the recogniser's own score, and
// a pose pushed off along a matched plane's normal is blamed on the offset
// gate, turned 180 degrees on "not in view".
TEST(SynthRecognition, ExplanationsAgreeWithTheRecogniser) {
  const SynthBench& b = bench();
  FrameProcessor proc(b.map_rec->calibration(), b.processing);
  const RecognizerOptions o;
  Recognizer rec(b.map, o);
  const Query q = b.subset("unchanged").front();
  const Frame f = b.rec(q).load(size_t(q.frame));
  ASSERT_TRUE(f.info.T_world_camera.has_value());
  const LocalModel query = proc.process(f);
  const RecognitionResult r = rec.localize(query);
  ASSERT_TRUE(r.known) << r.decision;

  const GroundTruthCheck gt = checkGroundTruth(b.map, r, *f.info.T_world_camera);
  ASSERT_EQ(gt.correct.size(), r.ranked.size());
  EXPECT_EQ(gt.fchi, 1) << "an unchanged query of the demo building is right first time";
  EXPECT_TRUE(gt.correct[0]);
  ASSERT_GE(gt.expected_model, 0);
  EXPECT_LT(gt.top_error_m, 0.2);

  const Hypothesis& top = r.ranked[0];
  const PoseExplanation at_top = explainPose(b.map, top.model, query, top.T_model_query, o);
  const Hypothesis again = rec.evaluatePose(query, top.model, top.T_model_query);
  EXPECT_NEAR(at_top.scored.score, again.score, 1e-6) << "the same scoring as the recogniser";
  EXPECT_EQ(at_top.matchedSurfaces(), int(again.surfaces.size()));
  ASSERT_EQ(at_top.surfaces.size(), b.map.models[size_t(top.model)].surfaces.size());
  for (const FeatureVerdict& v : at_top.surfaces) EXPECT_FALSE(v.why.empty());

  // Push the pose 0.4 m along the most informative matched model surface's normal.
  ASSERT_FALSE(top.surfaces.empty());
  const ModelSurface& s = b.map.models[size_t(top.model)].surfaces[size_t(top.surfaces[0].model)];
  Eigen::Isometry3d shifted = top.T_model_query;
  shifted.pretranslate(0.4 * s.n);
  const PoseExplanation pushed = explainPose(b.map, top.model, query, shifted, o);
  EXPECT_NE(pushed.surfaces[size_t(top.surfaces[0].model)].fate, FeatureFate::kMatched);
  int offset_gated = 0;
  for (const FeatureVerdict& v : pushed.surfaces) offset_gated += v.fate == FeatureFate::kOffset;
  EXPECT_GT(offset_gated, 0) << "a pose off along a normal fails on the offsets";

  Eigen::Isometry3d turned = top.T_model_query;
  turned.rotate(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()));
  const PoseExplanation away = explainPose(b.map, top.model, query, turned, o);
  int not_in_view = 0;
  for (const FeatureVerdict& v : away.surfaces) not_in_view += v.fate == FeatureFate::kNotInView;
  EXPECT_GT(not_in_view, int(away.surfaces.size()) / 2) << "looking the other way, most of the model is out of view";
  EXPECT_THROW(explainPose(b.map, int(b.map.models.size()), query, top.T_model_query, o), std::out_of_range);
}

TEST(SynthRecognition, BadInputNeverCrashes) {
  Map empty;
  empty.source = "empty-map";
  EXPECT_INPUT_ERROR(Recognizer(empty), "empty-map", "no local models");

  const SynthBench& b = bench();
  const RecognizerOptions o;
  Recognizer rec(b.map, o);
  const LocalModel nothing;
  const RecognitionResult r0 = rec.localize(nothing);
  EXPECT_FALSE(r0.known);
  EXPECT_TRUE(r0.ranked.empty());
  EXPECT_FALSE(r0.decision.empty());
  checkInvariants(r0, b.map, nothing, o, "no surfaces");

  // One surface only: no seed pair.
  LocalModel one;
  one.surfaces.push_back(makeSurface(Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0, 2), Eigen::Vector3d::UnitX(),
                                     Eigen::Vector4d(-1, 1, -1, 1), 5000));
  const RecognitionResult r1 = rec.localize(one);
  EXPECT_FALSE(r1.known);
  checkInvariants(r1, b.map, one, o, "one surface");

  // A frame whose depth is all zeros.
  const Query q = b.subset("unchanged").front();
  Frame f = b.rec(q).load(size_t(q.frame));
  f.depth_raw.setTo(0);
  FrameProcessor proc(b.map_rec->calibration(), b.processing);
  const LocalModel blank = proc.process(f);
  EXPECT_TRUE(blank.surfaces.empty());
  const RecognitionResult r2 = rec.localize(blank);
  EXPECT_FALSE(r2.known);
  EXPECT_FALSE(r2.decision.empty());
  checkInvariants(r2, b.map, blank, o, "zero depth");
}

// ------------------------------------------------------------ map frames

// A TUM recording of the map's first `n` frames without groundtruth.txt.
fs::path poselessCopy(const fs::path& map_dir, const fs::path& out, size_t n) {
  fs::create_directories(out / "rgb");
  fs::create_directories(out / "depth");
  fs::copy_file(map_dir / "calibration.json", out / "calibration.json");
  for (const char* list : {"rgb.txt", "depth.txt"}) {
    std::ifstream in(map_dir / list);
    std::ofstream o(out / list);
    std::string line;
    size_t k = 0;
    while (std::getline(in, line) && k < n) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream s(line);
      std::string t, file;
      s >> t >> file;
      fs::copy_file(map_dir / file, out / file);
      o << t << ' ' << file << '\n';
      ++k;
    }
  }
  return out;
}

TEST(SelectMapFrames, SelectionsAndTheirErrors) {
  const SynthBench& b = bench();
  test::TempDir tmp;
  const auto rec = openRecording(poselessCopy(b.tmp.path() / "map", tmp / "poseless", 5));
  ASSERT_EQ(rec->size(), 5u);
  ASSERT_FALSE(rec->hasGroundTruth());
  const std::string where = rec->root().string();

  MapBuildOptions o;
  o.selection = "keyframes";
  EXPECT_INPUT_ERROR(selectMapFrames(*rec, o), where, "poses");
  o.selection = "list";
  o.frames = {1, 7};
  EXPECT_INPUT_ERROR(selectMapFrames(*rec, o), where, "frame 7", "out of range");
  o.frames = {-1};
  EXPECT_INPUT_ERROR(selectMapFrames(*rec, o), "frame -1");
  o.frames = {3, 1};
  EXPECT_EQ(selectMapFrames(*rec, o), (std::vector<std::vector<int>>{{3}, {1}}));
  o.selection = "every";
  o.every_n = 2;
  EXPECT_EQ(selectMapFrames(*rec, o), (std::vector<std::vector<int>>{{0}, {2}, {4}}));
  o.selection = "auto";  // no poses: every N
  EXPECT_EQ(selectMapFrames(*rec, o), (std::vector<std::vector<int>>{{0}, {2}, {4}}));
  o.selection = "sometimes";
  EXPECT_INPUT_ERROR(selectMapFrames(*rec, o), where, "sometimes");
  MapBuildOptions kf;
  kf.selection = "keyframes";
  EXPECT_INPUT_ERROR(buildMap(*rec, b.processing, kf), where);

  // The synthetic map: one group per place, its images (up to 3 yaws) fused.
  const auto groups = selectMapFrames(*b.map_rec, MapBuildOptions{});
  std::set<int> places;
  int multi = 0;
  for (const auto& [frame, m] : b.map_frames) places.insert(m.place);
  EXPECT_EQ(groups.size(), places.size());
  std::set<int> seen;
  for (const auto& g : groups) {
    ASSERT_FALSE(g.empty());
    const int place = b.map_frames.at(g.front()).place;
    EXPECT_TRUE(seen.insert(place).second) << "place " << place << " in two groups";
    for (int f : g) EXPECT_EQ(b.map_frames.at(f).place, place) << "frame " << f;
    if (g.size() > 1) ++multi;
  }
  EXPECT_GT(multi, 0) << "some places have several yaws";
  // The built map: one local model per group, named after the reference
  // frame, with every image of the place as a source.
  ASSERT_EQ(b.map.models.size(), groups.size());
  for (size_t k = 0; k < groups.size(); ++k) {
    const LocalModel& m = b.map.models[k];
    EXPECT_EQ(m.id, int(k));
    EXPECT_EQ(m.name, b.map_rec->info(size_t(groups[k].front())).name);
    EXPECT_EQ(m.source_frames.size(), groups[k].size());
    EXPECT_EQ(m.T_model_source.size(), groups[k].size());
    EXPECT_TRUE(m.T_map_model.isApprox(*b.map_rec->info(size_t(groups[k].front())).T_world_camera, 1e-9));
    for (size_t s = 0; s < groups[k].size(); ++s) {
      const Eigen::Isometry3d T = m.T_map_model * m.T_model_source[s];
      EXPECT_TRUE(T.isApprox(*b.map_rec->info(size_t(groups[k][s])).T_world_camera, 1e-6)) << m.name << " " << s;
    }
  }
}

}  // namespace
}  // namespace facet
