// Helpers of gltf_export_test: loading a .gltf/.glb back with tinygltf,
// reading its accessors, and running the Khronos validator
// (tests/gltf/validate.js on node, with the gltf-validator module that
// scripts/setup.sh installs into BUILD_DIR/npm).
#pragma once
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sys/wait.h>
#include <string>
#include <vector>

namespace facet::gltf_test {

namespace fs = std::filesystem;

inline tinygltf::Model load(const fs::path& file) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  std::ifstream in(file, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  const bool binary = std::string(magic, 4) == "glTF";
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, file.string())
                         : loader.LoadASCIIFromFile(&model, &err, &warn, file.string());
  EXPECT_TRUE(ok) << file << ": " << err;
  EXPECT_TRUE(err.empty()) << err;
  EXPECT_TRUE(warn.empty()) << warn;
  return model;
}

// The node's local transform (T * R * S, or its matrix).
inline Eigen::Isometry3d nodeTransform(const tinygltf::Node& n) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (n.matrix.size() == 16) {
    T.matrix() = Eigen::Map<const Eigen::Matrix4d>(n.matrix.data());  // column-major, as glTF's
    return T;
  }
  if (n.rotation.size() == 4)
    T.linear() = Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]).toRotationMatrix();
  if (n.translation.size() == 3) T.translation() = Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]);
  EXPECT_TRUE(n.scale.empty());
  return T;
}

// The index of node `parent`'s child named `name`, or -1.
inline int child(const tinygltf::Model& g, int parent, const std::string& name) {
  for (int c : g.nodes[size_t(parent)].children)
    if (g.nodes[size_t(c)].name == name) return c;
  return -1;
}

inline std::vector<Eigen::Vector3f> readVec3(const tinygltf::Model& g, int accessor) {
  const tinygltf::Accessor& a = g.accessors[size_t(accessor)];
  EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  EXPECT_EQ(a.type, TINYGLTF_TYPE_VEC3);
  const tinygltf::BufferView& v = g.bufferViews[size_t(a.bufferView)];
  const size_t stride = v.byteStride ? v.byteStride : 12;
  const unsigned char* base = g.buffers[size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset;
  std::vector<Eigen::Vector3f> out(a.count);
  for (size_t i = 0; i < a.count; ++i) std::memcpy(out[i].data(), base + i * stride, 12);
  return out;
}

// min/max present and exactly the data's bounds (the validator's rule).
inline void expectBoundsMatch(const tinygltf::Model& g, int accessor) {
  const tinygltf::Accessor& a = g.accessors[size_t(accessor)];
  ASSERT_EQ(a.minValues.size(), 3u);
  ASSERT_EQ(a.maxValues.size(), 3u);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY), hi = -lo;
  for (const auto& p : readVec3(g, accessor)) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(float(a.minValues[size_t(k)]), lo[k]);
    EXPECT_EQ(float(a.maxValues[size_t(k)]), hi[k]);
  }
}

// ------------------------------------------------------------ the validator

inline fs::path npmDir() {
  if (const char* env = std::getenv("FACET_NPM_DIR"); env && *env) return env;
#ifdef FACET_NPM_DIR
  return FACET_NPM_DIR;
#else
  return {};
#endif
}

inline fs::path validatorModule() { return npmDir() / "node_modules" / "gltf-validator"; }

inline fs::path validateScript() {
#ifdef FACET_SOURCE_DIR
  return fs::path(FACET_SOURCE_DIR) / "tests" / "gltf" / "validate.js";
#else
  return {};
#endif
}

inline bool nodeOnPath() { return std::system("command -v node >/dev/null 2>&1") == 0; }

// Why the validator cannot run here ("" when it can).
inline std::string validatorMissing() {
  std::error_code ec;
  if (!nodeOnPath()) return "node is not installed: the Khronos glTF validator (npm gltf-validator) cannot run";
  if (!fs::exists(validatorModule() / "package.json", ec))
    return "the npm module gltf-validator is not in " + validatorModule().string() +
           " (scripts/setup.sh installs it when npm is present; FACET_NPM_DIR overrides the folder)";
  return "";
}

struct ValidatorRun {
  int exit_code = -1;
  int errors = 0, warnings = 0, infos = 0, hints = 0;  // summed over the files
  std::string output;
};

inline std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline ValidatorRun runValidator(const std::vector<fs::path>& files) {
  std::string cmd = "GLTF_VALIDATOR_DIR=" + shellQuote(validatorModule().string()) + " node " +
                    shellQuote(validateScript().string());
  for (const auto& f : files) cmd += " " + shellQuote(f.string());
  cmd += " 2>&1";
  ValidatorRun run;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return run;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) run.output.append(buf.data(), n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  const std::regex summary(R"((\d+) errors, (\d+) warnings, (\d+) infos, (\d+) hints)");
  for (std::sregex_iterator it(run.output.begin(), run.output.end(), summary), end; it != end; ++it) {
    run.errors += std::stoi((*it)[1]), run.warnings += std::stoi((*it)[2]);
    run.infos += std::stoi((*it)[3]), run.hints += std::stoi((*it)[4]);
  }
  return run;
}

}  // namespace facet::gltf_test
