#include "core/text_formats.h"

#include <Eigen/SVD>
#include <algorithm>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/text_parse.h"

namespace facet {

namespace {

std::ifstream openText(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path, "file does not exist");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a folder, expected a file");
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open for reading");
  return in;
}

// Reads `rows` lines of `cols` numbers each.
Eigen::MatrixXd readMatrixRows(text::LineReader& reader, int rows, int cols, const char* what) {
  Eigen::MatrixXd m(rows, cols);
  text::Line line;
  for (int r = 0; r < rows; ++r) {
    if (!reader.next(line))
      throw InputError(reader.source(), std::string("ends early: ") + what + " needs " +
                                            std::to_string(rows) + " rows, found " +
                                            std::to_string(r));
    text::expectTokens(line, cols, reader.source(), what);
    for (int c = 0; c < cols; ++c)
      m(r, c) = text::parseDouble(line.tokens[c], reader.source(), line.number);
  }
  return m;
}

void checkRigid(const Eigen::Matrix4d& T, const std::string& where) {
  if (!T.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-6))
    throw InputError(where, "last row of the pose matrix is not 0 0 0 1");
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  // 7-Scenes needs ~3e-4 slack; anything far from a rotation is wrong data.
  if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 2e-2) || R.determinant() <= 0)
    throw InputError(where, "rotation block of the pose matrix is not a rotation");
}

double jsonNumber(const nlohmann::json& j, const char* key, const std::string& source) {
  if (!j.contains(key)) throw InputError(source, std::string("missing \"") + key + "\"");
  const auto& v = j.at(key);
  if (!v.is_number()) throw InputError(source, std::string("\"") + key + "\" is not a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw InputError(source, std::string("\"") + key + "\" is not finite");
  return d;
}

int jsonInt(const nlohmann::json& j, const char* key, const std::string& source) {
  const double d = jsonNumber(j, key, source);
  if (d != std::floor(d) || d < 0 || d > 1e6)
    throw InputError(source, std::string("\"") + key + "\" is not a valid size");
  return int(d);
}

nlohmann::json parseJson(std::istream& in, const std::string& source) {
  nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw InputError(source, "is not valid JSON");
  if (!j.is_object()) throw InputError(source, "expected a JSON object");
  return j;
}

// A typo'd key would otherwise be silently ignored (and its default used).
void rejectUnknownKeys(const nlohmann::json& j, std::initializer_list<const char*> known,
                       const std::string& what, const std::string& source) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (std::find_if(known.begin(), known.end(), [&](const char* k) { return it.key() == k; }) !=
        known.end())
      continue;
    std::string list;
    for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
    throw InputError(source, "unknown key \"" + it.key() + "\" in " + what + " (known: " + list + ")");
  }
}

PinholeIntrinsics intrinsicsFromJson(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw InputError(source, "intrinsics must be a JSON object");
  rejectUnknownKeys(j, {"width", "height", "fx", "fy", "cx", "cy"}, "the intrinsics", source);
  PinholeIntrinsics k;
  k.width = jsonInt(j, "width", source);
  k.height = jsonInt(j, "height", source);
  k.fx = jsonNumber(j, "fx", source);
  k.fy = jsonNumber(j, "fy", source);
  k.cx = jsonNumber(j, "cx", source);
  k.cy = jsonNumber(j, "cy", source);
  k.check(source);
  return k;
}

nlohmann::json intrinsicsToJson(const PinholeIntrinsics& k) {
  return {{"width", k.width}, {"height", k.height}, {"fx", k.fx},
          {"fy", k.fy},       {"cx", k.cx},         {"cy", k.cy}};
}

}  // namespace

Eigen::Isometry3d orthonormalized(const Eigen::Matrix4d& T) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(T.topLeftCorner<3, 3>(),
                                        Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;
    R = U * svd.matrixV().transpose();
  }
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = R;
  out.translation() = T.topRightCorner<3, 1>();
  return out;
}

std::vector<StampedFile> readTumFileList(std::istream& in, const std::string& source) {
  text::LineReader reader(in, source);
  std::vector<StampedFile> out;
  text::Line line;
  while (reader.next(line)) {
    text::expectTokens(line, 2, source, "timestamp and file name");
    StampedFile f;
    f.timestamp_s = text::parseDouble(line.tokens[0], source, line.number);
    f.file = std::string(line.tokens[1]);
    if (f.file.find("..") != std::string::npos || (!f.file.empty() && f.file[0] == '/'))
      throw InputError(text::where(source, line.number),
                       "file name must be relative to the recording folder: '" + f.file + "'");
    out.push_back(std::move(f));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const StampedFile& a, const StampedFile& b) { return a.timestamp_s < b.timestamp_s; });
  return out;
}

std::vector<StampedPose> readTumTrajectory(std::istream& in, const std::string& source) {
  text::LineReader reader(in, source);
  std::vector<StampedPose> out;
  text::Line line;
  while (reader.next(line)) {
    text::expectTokens(line, 8, source, "timestamp tx ty tz qx qy qz qw");
    double v[8];
    for (int i = 0; i < 8; ++i) v[i] = text::parseDouble(line.tokens[i], source, line.number);
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    const double n = q.norm();
    if (!(n > 0.5 && n < 1.5))
      throw InputError(text::where(source, line.number),
                       "quaternion norm " + std::to_string(n) + " is far from 1");
    StampedPose p;
    p.timestamp_s = v[0];
    p.T_world_camera.linear() = q.normalized().toRotationMatrix();
    p.T_world_camera.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    out.push_back(p);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.timestamp_s < b.timestamp_s; });
  return out;
}

Eigen::Isometry3d readPoseMatrix(std::istream& in, const std::string& source) {
  text::LineReader reader(in, source);
  const Eigen::Matrix4d T = readMatrixRows(reader, 4, 4, "a 4x4 pose matrix row");
  text::Line extra;
  if (reader.next(extra))
    throw InputError(text::where(source, extra.number), "unexpected data after the 4x4 matrix");
  checkRigid(T, source);
  return orthonormalized(T);
}

PinholeIntrinsics readIntrinsicsMatrix(std::istream& in, const std::string& source, int width,
                                       int height) {
  text::LineReader reader(in, source);
  const Eigen::Matrix3d K = readMatrixRows(reader, 3, 3, "a 3x3 camera matrix row");
  text::Line extra;
  if (reader.next(extra))
    throw InputError(text::where(source, extra.number), "unexpected data after the 3x3 matrix");
  if (K(0, 1) != 0 || K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1)
    throw InputError(source, "not a pinhole camera matrix (expected [fx 0 cx; 0 fy cy; 0 0 1])");
  PinholeIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = K(0, 0);
  k.fy = K(1, 1);
  k.cx = K(0, 2);
  k.cy = K(1, 2);
  k.check(source);
  return k;
}

std::map<int, Eigen::Isometry3d> readRedwoodLog(std::istream& in, const std::string& source) {
  text::LineReader reader(in, source);
  std::map<int, Eigen::Isometry3d> out;
  text::Line line;
  while (reader.next(line)) {
    text::expectTokens(line, 3, source, "the header 'i j n' of a pose");
    const int id = text::parseIndex(line.tokens[0], source, line.number);
    const int header_line = line.number;
    const Eigen::Matrix4d T = readMatrixRows(reader, 4, 4, "a 4x4 pose matrix row");
    checkRigid(T, text::where(source, header_line));
    if (!out.emplace(id, orthonormalized(T)).second)
      throw InputError(text::where(source, header_line),
                       "frame " + std::to_string(id) + " has a second pose");
  }
  return out;
}

PinholeIntrinsics readOpen3dIntrinsics(std::istream& in, const std::string& source) {
  const nlohmann::json j = parseJson(in, source);
  PinholeIntrinsics k;
  k.width = jsonInt(j, "width", source);
  k.height = jsonInt(j, "height", source);
  if (!j.contains("intrinsic_matrix") || !j["intrinsic_matrix"].is_array() ||
      j["intrinsic_matrix"].size() != 9)
    throw InputError(source, "\"intrinsic_matrix\" must be an array of 9 numbers");
  double m[9];
  for (int i = 0; i < 9; ++i) {
    const auto& v = j["intrinsic_matrix"][i];
    if (!v.is_number()) throw InputError(source, "\"intrinsic_matrix\" holds a non-number");
    m[i] = v.get<double>();
  }
  // Column-major 3x3: [fx 0 0 | 0 fy 0 | cx cy 1].
  if (m[1] != 0 || m[2] != 0 || m[3] != 0 || m[5] != 0 || m[8] != 1)
    throw InputError(source, "\"intrinsic_matrix\" is not a column-major pinhole matrix "
                             "[fx, 0, 0, 0, fy, 0, cx, cy, 1]" +
                                 std::string(m[2] != 0 || m[5] != 0 ? " (written row-major?)" : ""));
  k.fx = m[0];
  k.fy = m[4];
  k.cx = m[6];
  k.cy = m[7];
  k.check(source);
  return k;
}

RgbdCalibration readCalibrationJson(std::istream& in, const std::string& source,
                                    const RgbdCalibration& base) {
  const nlohmann::json j = parseJson(in, source);
  static const char* kKnown[] = {"depth_intrinsics", "color_intrinsics", "T_color_depth",
                                 "depth_units_per_m", "comment"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::find_if(std::begin(kKnown), std::end(kKnown),
                     [&](const char* k) { return it.key() == k; }) == std::end(kKnown))
      throw InputError(source, "unknown key \"" + it.key() +
                                   "\" (known: depth_intrinsics, color_intrinsics, "
                                   "T_color_depth, depth_units_per_m, comment)");
  RgbdCalibration c = base;
  if (j.contains("depth_intrinsics")) c.depth = intrinsicsFromJson(j["depth_intrinsics"], source);
  if (j.contains("color_intrinsics")) c.color = intrinsicsFromJson(j["color_intrinsics"], source);
  if (j.contains("depth_units_per_m")) c.depth_units_per_m = jsonNumber(j, "depth_units_per_m", source);
  if (j.contains("T_color_depth")) {
    const auto& t = j["T_color_depth"];
    if (t.is_object())
      rejectUnknownKeys(t, {"translation_m", "rotation_xyzw"}, "\"T_color_depth\"", source);
    auto vec = [&](const char* key, size_t n, double* out) {
      if (!t.is_object() || !t.contains(key) || !t[key].is_array() || t[key].size() != n)
        throw InputError(source, std::string("\"T_color_depth.") + key + "\" must be an array of " +
                                     std::to_string(n) + " numbers");
      for (size_t i = 0; i < n; ++i) {
        if (!t[key][i].is_number())
          throw InputError(source, std::string("\"T_color_depth.") + key + "\" holds a non-number");
        out[i] = t[key][i].get<double>();
      }
    };
    double tr[3], q[4] = {0, 0, 0, 1};
    vec("translation_m", 3, tr);
    if (t.contains("rotation_xyzw")) vec("rotation_xyzw", 4, q);
    const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
    if (!(quat.norm() > 0.5 && quat.norm() < 1.5))
      throw InputError(source, "\"T_color_depth.rotation_xyzw\" is not a unit quaternion");
    c.T_color_depth = Eigen::Isometry3d::Identity();
    c.T_color_depth.linear() = quat.normalized().toRotationMatrix();
    c.T_color_depth.translation() = Eigen::Vector3d(tr[0], tr[1], tr[2]);
  }
  c.check(source);
  return c;
}

void writeCalibrationJson(std::ostream& out, const RgbdCalibration& c) {
  const Eigen::Quaterniond q(c.T_color_depth.linear());
  const Eigen::Vector3d t = c.T_color_depth.translation();
  nlohmann::json j = {
      {"depth_intrinsics", intrinsicsToJson(c.depth)},
      {"color_intrinsics", intrinsicsToJson(c.color)},
      {"T_color_depth",
       {{"translation_m", {t.x(), t.y(), t.z()}}, {"rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}}}},
      {"depth_units_per_m", c.depth_units_per_m}};
  out << j.dump(2) << "\n";
}

bool interpolatePose(const std::vector<StampedPose>& traj, double t, double max_gap_s,
                     Eigen::Isometry3d* T_world_camera) {
  if (traj.empty()) return false;
  auto it = std::lower_bound(traj.begin(), traj.end(), t,
                             [](const StampedPose& p, double time) { return p.timestamp_s < time; });
  if (it != traj.end() && it->timestamp_s == t) {
    *T_world_camera = it->T_world_camera;
    return true;
  }
  if (it == traj.begin() || it == traj.end()) return false;
  const StampedPose& a = *(it - 1);
  const StampedPose& b = *it;
  if (t - a.timestamp_s > max_gap_s || b.timestamp_s - t > max_gap_s) return false;
  const double s = (t - a.timestamp_s) / (b.timestamp_s - a.timestamp_s);
  const Eigen::Quaterniond qa(a.T_world_camera.linear()), qb(b.T_world_camera.linear());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = qa.slerp(s, qb).toRotationMatrix();
  T.translation() = (1 - s) * a.T_world_camera.translation() + s * b.T_world_camera.translation();
  *T_world_camera = T;
  return true;
}

// Path overloads.
std::vector<StampedFile> readTumFileList(const std::filesystem::path& p) {
  auto in = openText(p);
  return readTumFileList(in, p.string());
}
std::vector<StampedPose> readTumTrajectory(const std::filesystem::path& p) {
  auto in = openText(p);
  return readTumTrajectory(in, p.string());
}
Eigen::Isometry3d readPoseMatrix(const std::filesystem::path& p) {
  auto in = openText(p);
  return readPoseMatrix(in, p.string());
}
PinholeIntrinsics readIntrinsicsMatrix(const std::filesystem::path& p, int w, int h) {
  auto in = openText(p);
  return readIntrinsicsMatrix(in, p.string(), w, h);
}
std::map<int, Eigen::Isometry3d> readRedwoodLog(const std::filesystem::path& p) {
  auto in = openText(p);
  return readRedwoodLog(in, p.string());
}
PinholeIntrinsics readOpen3dIntrinsics(const std::filesystem::path& p) {
  auto in = openText(p);
  return readOpen3dIntrinsics(in, p.string());
}
RgbdCalibration readCalibrationJson(const std::filesystem::path& p, const RgbdCalibration& base) {
  auto in = openText(p);
  return readCalibrationJson(in, p.string(), base);
}

}  // namespace facet
