// Place recognition (core/recognition): the geometry helpers a local model is
// built with (moving surfaces and lines between frames, ranking, fusion of
// one viewpoint's images), the choice of map frames, and the recogniser on
// the small synthetic building of `facet synth bench` (generated once per
// binary) and, when present, on 7-Scenes redkitchen.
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
#include "test_support.h"

namespace facet {
namespace {

namespace fs = std::filesystem;
using namespace recognition;
using Poses = std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>;

constexpr double kDeg = M_PI / 180.0;

Eigen::Isometry3d pose(double angle_rad, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

double rotationDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() / kDeg;
}

// A surface on the plane through `centroid` with normal `n`; S_F's x axis is
// `x_hint` made orthogonal to n, y = n x x.
ModelSurface makeSurface(const Eigen::Vector3d& n_in, const Eigen::Vector3d& centroid, const Eigen::Vector3d& x_hint,
                         const Eigen::Vector4d& extent, int pixels,
                         const Eigen::Matrix3d& cov = Eigen::Vector3d(1e-5, 1e-5, 1e-5).asDiagonal()) {
  ModelSurface s;
  s.n = n_in.normalized();
  s.centroid_m = centroid;
  s.rho_m = s.n.dot(centroid);
  const Eigen::Vector3d x = (x_hint - s.n * s.n.dot(x_hint)).normalized();
  s.R_model_surface.col(0) = x;
  s.R_model_surface.col(1) = s.n.cross(x);
  s.R_model_surface.col(2) = s.n;
  s.cov_s1_s2_rho = cov;
  s.extent_m = extent;
  s.pixel_count = pixels;
  s.area_m2 = (extent[1] - extent[0]) * (extent[3] - extent[2]);
  return s;
}

// ------------------------------------------------------------ transforms

// (s1, s2, rho) of the plane of `s` perturbed by (s1, s2, drho), moved by T_b_a
// and measured again about `b` (the moved surface): the map whose Jacobian
// the covariance transform must be.
Eigen::Vector3d remeasure(const ModelSurface& s, const ModelSurface& b, const Eigen::Isometry3d& T_b_a,
                          const Eigen::Vector3d& x) {
  const Eigen::Vector3d n_a = (s.R_model_surface * Eigen::Vector3d(x[0], x[1], 1.0)).normalized();
  const double rho_a = s.rho_m + x[2];
  const Eigen::Vector3d n_b = T_b_a.linear() * n_a;
  // A point of the perturbed plane moved to b fixes the moved plane's offset.
  const Eigen::Vector3d p_a = n_a * rho_a;
  const double rho_b = n_b.dot(T_b_a * p_a);
  const Eigen::Vector3d v = b.R_model_surface.transpose() * n_b;
  return Eigen::Vector3d(v.x() / v.z(), v.y() / v.z(), rho_b - b.rho_m);
}

TEST(TransformSurface, RoundTripPlaneAndCovarianceJacobian) {
  Eigen::Matrix3d A;
  A << 0.010, 0.002, 0.000, -0.003, 0.008, 0.000, 0.004, -0.002, 0.012;
  const Eigen::Matrix3d cov = A * A.transpose();  // correlated (s1, s2, rho)
  const ModelSurface s = makeSurface(Eigen::Vector3d(0.2, -0.1, -1), Eigen::Vector3d(0.3, 0.2, 2.5),
                                     Eigen::Vector3d(1, 0.1, 0), Eigen::Vector4d(-0.5, 0.7, -0.4, 0.3), 1234, cov);
  const Eigen::Isometry3d T = pose(0.7, Eigen::Vector3d(0.3, 1, 0.2), Eigen::Vector3d(0.4, -0.2, 1.1));

  const ModelSurface b = transformSurface(s, T);
  // The moved plane: unit normal, n . p = rho at its centroid and at any
  // moved point of the original plane; the axes stay a rotation with z = n.
  EXPECT_NEAR(b.n.norm(), 1.0, 1e-12);
  EXPECT_NEAR(b.n.dot(b.centroid_m), b.rho_m, 1e-12);
  EXPECT_TRUE(b.centroid_m.isApprox(T * s.centroid_m, 1e-12));
  for (const Eigen::Vector2d& uv : {Eigen::Vector2d(0.4, -0.3), Eigen::Vector2d(-1.5, 2.0)}) {
    const Eigen::Vector3d p = s.centroid_m + s.R_model_surface.col(0) * uv.x() + s.R_model_surface.col(1) * uv.y();
    EXPECT_NEAR(b.n.dot(T * p), b.rho_m, 1e-12);
  }
  EXPECT_TRUE((b.R_model_surface.transpose() * b.R_model_surface).isIdentity(1e-12));
  EXPECT_NEAR(b.R_model_surface.determinant(), 1.0, 1e-12);
  EXPECT_TRUE(b.R_model_surface.col(2).isApprox(b.n, 1e-12));
  // Rho changed (the origin moved): the test below is not trivially B = I.
  EXPECT_GT(std::abs(b.rho_m - s.rho_m), 0.1);

  // Back by T^-1: the same surface.
  const ModelSurface back = transformSurface(b, T.inverse());
  EXPECT_TRUE(back.n.isApprox(s.n, 1e-12));
  EXPECT_NEAR(back.rho_m, s.rho_m, 1e-12);
  EXPECT_TRUE(back.centroid_m.isApprox(s.centroid_m, 1e-12));
  EXPECT_TRUE(back.R_model_surface.isApprox(s.R_model_surface, 1e-12));
  EXPECT_LT((back.cov_s1_s2_rho - s.cov_s1_s2_rho).norm(), 1e-12 * s.cov_s1_s2_rho.norm() + 1e-18);
  EXPECT_EQ(back.extent_m, s.extent_m);
  EXPECT_EQ(back.pixel_count, s.pixel_count);

  // Covariance: J C J^T with J the numerical Jacobian of "perturb, move,
  // measure again".
  Eigen::Matrix3d J;
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d dx = Eigen::Vector3d::Zero();
    dx[k] = h;
    J.col(k) = (remeasure(s, b, T, dx) - remeasure(s, b, T, -dx)) / (2 * h);
  }
  EXPECT_TRUE(remeasure(s, b, T, Eigen::Vector3d::Zero()).isZero(1e-12));
  const Eigen::Matrix3d expected = J * cov * J.transpose();
  EXPECT_LT((b.cov_s1_s2_rho - expected).norm(), 1e-6 * expected.norm())
      << "transformSurface's covariance\n" << b.cov_s1_s2_rho << "\nnumerical\n" << expected;
}

TEST(TransformLine, RoundTripAndCovariance) {
  ModelLine l;
  l.p0_m = Eigen::Vector3d(-0.2, 0.5, 2.0);
  l.p1_m = Eigen::Vector3d(0.6, 0.4, 2.3);
  l.length_m = (l.p1_m - l.p0_m).norm();
  l.direction = (l.p1_m - l.p0_m) / l.length_m;
  Eigen::Matrix3d A;
  A << 0.01, 0.003, 0, 0, 0.02, 0.001, 0.002, 0, 0.03;
  l.cov_p0_m2 = A * A.transpose();
  l.cov_p1_m2 = 2 * A.transpose() * A;
  l.type = 2, l.support_px = 77;
  const Eigen::Isometry3d T = pose(-1.1, Eigen::Vector3d(1, -0.5, 0.3), Eigen::Vector3d(-0.3, 0.8, 0.5));
  const ModelLine b = transformLine(l, T);
  EXPECT_TRUE(b.p0_m.isApprox(T * l.p0_m, 1e-12));
  EXPECT_TRUE(b.p1_m.isApprox(T * l.p1_m, 1e-12));
  EXPECT_TRUE(b.direction.isApprox((b.p1_m - b.p0_m) / b.length_m, 1e-12));
  EXPECT_NEAR(b.length_m, (b.p1_m - b.p0_m).norm(), 1e-12);
  // A covariance moves with the points: the variance along any direction v
  // in a equals that along R v in b.
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.3, -1, 0.5)}) {
    const Eigen::Vector3d w = T.linear() * v;
    EXPECT_NEAR(w.dot(b.cov_p0_m2 * w), v.dot(l.cov_p0_m2 * v), 1e-15);
    EXPECT_NEAR(w.dot(b.cov_p1_m2 * w), v.dot(l.cov_p1_m2 * v), 1e-15);
  }
  const ModelLine back = transformLine(b, T.inverse());
  EXPECT_TRUE(back.p0_m.isApprox(l.p0_m, 1e-12));
  EXPECT_TRUE(back.p1_m.isApprox(l.p1_m, 1e-12));
  EXPECT_TRUE(back.direction.isApprox(l.direction, 1e-12));
  EXPECT_TRUE(back.cov_p0_m2.isApprox(l.cov_p0_m2, 1e-12));
  EXPECT_TRUE(back.cov_p1_m2.isApprox(l.cov_p1_m2, 1e-12));
  EXPECT_EQ(back.type, 2);
  EXPECT_EQ(back.support_px, 77);
}

// ------------------------------------------------------------ ranking

TEST(RankSurfaces, RareFloorFirstAndTiesKeepTheirOrder) {
  // Camera frame: y down, so a floor's normal (towards the camera) is -y.
  std::vector<ModelSurface> s;
  auto add = [&](const Eigen::Vector3d& n, int pixels, double tag) {
    ModelSurface m = makeSurface(n, -2.0 * n, Eigen::Vector3d(0.3, 0.2, 0.1).cross(n), Eigen::Vector4d(-1, 1, -1, 1),
                                 pixels);
    m.area_m2 = tag;  // identifies the surface after sorting
    s.push_back(m);
  };
  add(Eigen::Vector3d(1, 0, 0), 20000, 0);   // walls facing +x ...
  add(Eigen::Vector3d(1, 0, 0), 15000, 1);
  add(Eigen::Vector3d(0, 0, -1), 20000, 2);  // ... and -z
  add(Eigen::Vector3d(0, 0, -1), 10000, 3);
  add(Eigen::Vector3d(1, 0, 0), 10000, 4);
  add(Eigen::Vector3d(0, 0, -1), 15000, 5);
  add(Eigen::Vector3d(0, -1, 0), 800, 6);    // the floor: 800 pixels
  add(Eigen::Vector3d(0, 0, -1), 10000, 7);  // same weight as 3 and 4
  add(Eigen::Vector3d(1, 0, 0), 10000, 8);
  rankSurfaces(&s);
  ASSERT_EQ(s.size(), 9u);
  EXPECT_EQ(s[0].area_m2, 6) << "the floor (fewest pixels, only surface facing up) ranks first";
  EXPECT_NEAR(s[0].informativeness, 1.0, 1e-12);  // 800 / 800
  // Walls: pixels / 55000 (x) and pixels / 55000 (z) -- equal totals, so
  // equal pixel counts tie, and ties keep the input order.
  std::vector<double> order;
  for (const auto& m : s) order.push_back(m.area_m2);
  EXPECT_EQ(order, (std::vector<double>{6, 0, 2, 1, 5, 3, 4, 7, 8}));
  EXPECT_NEAR(s[1].informativeness, 20000.0 / 55000, 1e-12);
  for (size_t i = 1; i < s.size(); ++i) EXPECT_GE(s[i - 1].informativeness, s[i].informativeness);
}

// ------------------------------------------------------------ fusion

// One wall at z = 3 m seen from one position: view a straight on (world x
// -1.5..1.5, y -1.2..0.9), view b turned 30 deg about the vertical (camera
// y) seeing x 0.2..3.2, y -1.0..1.1; b also sees a parallel wall 0.4 m
// behind, a sees the floor.
struct TwoViews {
  std::vector<LocalModel> parts;
  Poses T_a_part;
  Eigen::Isometry3d X = pose(0.1, Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0.01, 0, 0));  // b's second source

  explicit TwoViews(int pixels_a, int pixels_b) {
    const Eigen::Isometry3d T_ab = pose(30 * kDeg, Eigen::Vector3d::UnitY(), Eigen::Vector3d::Zero());
    const Eigen::Matrix3d R_ba = T_ab.linear().transpose();
    const Eigen::Vector3d n(0, 0, -1);
    LocalModel a;
    a.name = "frame-a";
    a.source_frames = {"frame-a"};
    a.T_model_source = {Eigen::Isometry3d::Identity()};
    // a's x axis = world x, y = n x x = world -y: y extent is -(world y).
    a.surfaces.push_back(makeSurface(n, Eigen::Vector3d(0, 0, 3), Eigen::Vector3d::UnitX(),
                                     Eigen::Vector4d(-1.5, 1.5, -0.9, 1.2), pixels_a));
    a.surfaces.push_back(makeSurface(Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 1.2, 2.0),
                                     Eigen::Vector3d::UnitX(), Eigen::Vector4d(-1, 1, -0.5, 0.5), 2000));
    ModelLine edge;  // the wall's top edge, seen by both
    edge.p0_m = Eigen::Vector3d(-1.0, -1.2, 3), edge.p1_m = Eigen::Vector3d(1.5, -1.2, 3);
    edge.length_m = 2.5, edge.direction = Eigen::Vector3d::UnitX();
    edge.cov_p0_m2 = edge.cov_p1_m2 = 1e-4 * Eigen::Matrix3d::Identity();
    a.lines.push_back(edge);
    LocalModel b;
    b.name = "frame-b";
    b.source_frames = {"frame-b", "frame-b2"};
    b.T_model_source = {Eigen::Isometry3d::Identity(), X};
    // b's x axis = world -x, so its y = world +y.
    b.surfaces.push_back(makeSurface(R_ba * n, R_ba * Eigen::Vector3d(1.7, 0.05, 3), R_ba * -Eigen::Vector3d::UnitX(),
                                     Eigen::Vector4d(-1.5, 1.5, -1.05, 1.05), pixels_b));
    b.surfaces.push_back(makeSurface(R_ba * n, R_ba * Eigen::Vector3d(2.5, 0, 3.4), R_ba * Eigen::Vector3d::UnitX(),
                                     Eigen::Vector4d(-0.5, 0.5, -1, 1), 1500));
    ModelLine edge_b = edge;  // the same edge, a bit further along
    edge_b.p0_m = R_ba * Eigen::Vector3d(0.5, -1.2, 3.005), edge_b.p1_m = R_ba * Eigen::Vector3d(1.4, -1.2, 3.005);
    edge_b.length_m = 0.9, edge_b.direction = R_ba * Eigen::Vector3d::UnitX();
    ModelLine other = edge_b;  // a vertical line elsewhere
    other.p0_m = R_ba * Eigen::Vector3d(2.5, -1, 3.4), other.p1_m = R_ba * Eigen::Vector3d(2.5, 1, 3.4);
    other.length_m = 2, other.direction = R_ba * Eigen::Vector3d::UnitY();
    b.lines = {edge_b, other};
    parts = {a, b};
    T_a_part = {Eigen::Isometry3d::Identity(), T_ab};
  }
};

// World-x and world-y span of a fused surface's extent box (frame a).
Eigen::Vector4d worldSpan(const ModelSurface& s) {
  Eigen::Vector4d span(1e9, -1e9, 1e9, -1e9);
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d p = s.centroid_m + s.R_model_surface.col(0) * s.extent_m[c & 1 ? 1 : 0] +
                              s.R_model_surface.col(1) * s.extent_m[c & 2 ? 3 : 2];
    span[0] = std::min(span[0], p.x()), span[1] = std::max(span[1], p.x());
    span[2] = std::min(span[2], p.y()), span[3] = std::max(span[3], p.y());
  }
  return span;
}

TEST(FuseLocalModels, OneWallFromTwoViewingAnglesBecomesOneSurface) {
  // Both branches: the first view better supported, then the second.
  for (const auto& px : {std::pair<int, int>{6000, 3000}, std::pair<int, int>{3000, 6000}}) {
    SCOPED_TRACE("pixels a " + std::to_string(px.first) + ", b " + std::to_string(px.second));
    const TwoViews v(px.first, px.second);
    const LocalModel f = fuseLocalModels(v.parts, v.T_a_part, 40, 30);
    EXPECT_EQ(f.name, "frame-a");
    ASSERT_EQ(f.surfaces.size(), 3u) << "the wall once, the floor and the wall behind apart";
    int walls = 0;
    for (const auto& s : f.surfaces) {
      ASSERT_NEAR(s.n.norm(), 1.0, 1e-9);
      EXPECT_NEAR(s.n.dot(s.centroid_m), s.rho_m, 1e-9);
      if (s.n.z() > 0.99 || s.n.z() < -0.99) {
        if (std::abs(s.rho_m + 3.0) < 1e-6) {
          ++walls;
          EXPECT_EQ(s.pixel_count, 9000);
          const Eigen::Vector4d span = worldSpan(s);
          EXPECT_NEAR(span[0], -1.5, 1e-6) << "covers view a's left end";
          EXPECT_NEAR(span[1], 3.2, 1e-6) << "and view b's right end";
          EXPECT_NEAR(span[2], -1.2, 1e-6);
          EXPECT_NEAR(span[3], 1.1, 1e-6);
        } else {
          EXPECT_NEAR(s.rho_m, -3.4, 1e-6) << "the parallel wall behind stays separate";
          EXPECT_EQ(s.pixel_count, 1500);
        }
      } else {
        EXPECT_NEAR(s.n.y(), -1.0, 1e-9);  // the floor
        EXPECT_EQ(s.pixel_count, 2000);
      }
    }
    EXPECT_EQ(walls, 1);
    // Ranked again.
    for (size_t i = 1; i < f.surfaces.size(); ++i)
      EXPECT_GE(f.surfaces[i - 1].informativeness, f.surfaces[i].informativeness);
    // The shared edge once, the vertical line kept.
    EXPECT_EQ(f.lines.size(), 2u);
    // Sources carried over, poses composed into frame a.
    ASSERT_EQ(f.source_frames, (std::vector<std::string>{"frame-a", "frame-b", "frame-b2"}));
    ASSERT_EQ(f.T_model_source.size(), 3u);
    EXPECT_TRUE(f.T_model_source[0].isApprox(Eigen::Isometry3d::Identity()));
    EXPECT_TRUE(f.T_model_source[1].isApprox(v.T_a_part[1], 1e-12));
    EXPECT_TRUE(f.T_model_source[2].isApprox(v.T_a_part[1] * v.X, 1e-12));
  }
}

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

// What every RecognitionResult promises.
void checkInvariants(const RecognitionResult& r, const Map& map, const LocalModel& query,
                     const RecognizerOptions& o, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_FALSE(r.decision.empty());
  EXPECT_LE(int(r.ranked.size()), o.keep_top);
  double sum = 0;
  for (size_t k = 0; k < r.ranked.size(); ++k) {
    const Hypothesis& h = r.ranked[k];
    if (k > 0) {
      EXPECT_GE(r.ranked[k - 1].score + r.ranked[k - 1].log_prior, h.score + h.log_prior)
          << "ranked by score + log prior, rank " << k;
    }
    // The prior: 0 inside a place, -place_margin_nats outside.
    EXPECT_EQ(h.log_prior, h.in_place ? 0.0 : -o.place_margin_nats);
    if (k == 0 && !h.in_place) {
      EXPECT_FALSE(r.known) << "the answer's pose is outside every place";
    }
    EXPECT_GE(h.posterior, 0.0);
    EXPECT_LE(h.posterior, 1.0);
    sum += h.posterior;
    ASSERT_GE(h.model, 0);
    ASSERT_LT(h.model, int(map.models.size()));
    const LocalModel& m = map.models[size_t(h.model)];
    double llr = 0;
    std::set<int> q_used, m_used;
    for (const FeatureMatch& fm : h.surfaces) {
      EXPECT_TRUE(q_used.insert(fm.query).second) << "query surface " << fm.query << " matched twice, rank " << k;
      EXPECT_TRUE(m_used.insert(fm.model).second) << "model surface " << fm.model << " matched twice, rank " << k;
      EXPECT_GE(fm.query, 0);
      EXPECT_LT(fm.query, int(query.surfaces.size()));
      EXPECT_GE(fm.model, 0);
      EXPECT_LT(fm.model, int(m.surfaces.size()));
      llr += fm.llr();
    }
    q_used.clear(), m_used.clear();
    for (const FeatureMatch& fm : h.lines) {
      EXPECT_TRUE(q_used.insert(fm.query).second) << "query line " << fm.query << " matched twice, rank " << k;
      EXPECT_TRUE(m_used.insert(fm.model).second) << "model line " << fm.model << " matched twice, rank " << k;
      EXPECT_LT(fm.query, int(query.lines.size()));
      EXPECT_LT(fm.model, int(m.lines.size()));
      llr += fm.llr();
    }
    // The free-space penalty: each contradicted model surface costs the same.
    EXPECT_NEAR(h.free_space_llr, -o.free_space_nats * double(h.contradicted.size()), 1e-9) << "rank " << k;
    for (int c : h.contradicted) EXPECT_TRUE(c >= 0 && c < int(m.surfaces.size())) << "rank " << k;
    llr += h.free_space_llr;
    EXPECT_NEAR(h.score, llr, 1e-3) << "score = sum of the matches' LLRs plus the free-space term, rank " << k;
  }
  EXPECT_LE(sum, 1.0 + 1e-9);
  if (!r.ranked.empty()) {
    EXPECT_EQ(r.score, r.ranked.front().score);
    EXPECT_EQ(r.posterior, r.ranked.front().posterior);
  } else {
    EXPECT_FALSE(r.known);
  }
  if (r.known) {
    EXPECT_GE(r.model, 0);
    EXPECT_GE(r.score, o.min_score);
    EXPECT_TRUE(r.T_map_query.isApprox(map.models[size_t(r.model)].T_map_model * r.T_model_query, 1e-9));
  }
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

// ------------------------------------------------------------ 7-Scenes

TEST(SevenScenesRecognition, KeyframeMapAndAPositiveQuery) {
  const fs::path dir = test::dataDir() / "7scenes-redkitchen-seq01";
  std::error_code ec;
  if (!fs::exists(dir, ec))
    GTEST_SKIP() << "real data not found: " << dir.string()
                 << " (set FACET_DATA_DIR to the shared data folder, see ../shared/data/README.md)";
  RecordingOptions ro;
  ro.format = "7scenes";
  ro.calibration_file = test::sourceDir() / "assets/calibration/7scenes-kinect.json";
  const auto rec = openRecording(dir, ro);
  MapBuildOptions mo;
  mo.selection = "keyframes";
  mo.first = 0, mo.last = 499;
  mo.fuse_radius_m = 0;
  mo.threads = 2;
  const FrameProcessorOptions processing = frameProcessorOptionsFromParams(ParamSet{}, "HSV16S");
  const Map map = buildMap(*rec, processing, mo);
  std::vector<std::string> names;
  for (const auto& m : map.models) names.push_back(m.name);
  std::vector<std::string> expected;
  for (int f : {0, 57, 96, 127, 173, 207, 241, 276, 308, 335, 364, 399, 443, 467, 492}) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "frame-%06d", f);
    expected.push_back(buf);
  }
  ASSERT_EQ(names, expected);

  const RecognizerOptions o;
  Recognizer recognizer(map, o);
  FrameProcessor proc(rec->calibration(), processing);
  // Positives of the protocol (a keyframe within 0.5 m and 30 deg of the
  // truth) along the query half, and negatives from the stretch of the take
  // the keyframes do not cover (today all 50 such positives from 500-740 and
  // 910-995 are recognised within 0.1 m / 3 deg, and 800-900 rejected).
  for (const int frame : {500, 600, 700, 950, 830, 880}) {
    SCOPED_TRACE("7-Scenes frame " + std::to_string(frame));
    const Frame f = rec->load(size_t(frame));
    ASSERT_TRUE(f.info.T_world_camera.has_value());
    const Eigen::Isometry3d& T = *f.info.T_world_camera;
    std::set<int> positives;
    double nearest = 1e9;
    for (const auto& m : map.models) {
      const double d = (m.T_map_model.translation() - T.translation()).norm();
      if (d <= 0.5 && opticalAxisAngleDeg(m.T_map_model, T) <= 30) positives.insert(m.id);
      nearest = std::min(nearest, d);
    }
    const LocalModel query = proc.process(f);
    const RecognitionResult r = recognizer.localize(query);
    checkInvariants(r, map, query, o, "7-Scenes frame " + std::to_string(frame));
    if (frame < 800 || frame > 900) {
      ASSERT_FALSE(positives.empty()) << "the protocol calls it a positive";
      EXPECT_TRUE(r.known) << r.decision;
      EXPECT_EQ(positives.count(r.model), 1u) << r.decision;
      EXPECT_LE((r.T_map_query.translation() - T.translation()).norm(), 0.2) << r.decision;
      EXPECT_LE(rotationDeg(r.T_map_query, T), 10) << r.decision;
    } else {
      ASSERT_TRUE(positives.empty()) << "the protocol calls it unknown";
      EXPECT_FALSE(r.known) << r.decision << " (nearest keyframe " << nearest << " m)";
    }
  }
}

}  // namespace
}  // namespace facet
