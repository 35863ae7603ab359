// Internal to facet_maps (gltf_export.cpp): a thin layer over tinygltf's
// Model that appends geometry to one buffer and keeps every accessor and
// material as the Khronos validator wants them (POSITION min/max, 4-byte
// aligned vertex elements, buffer view targets, no unused objects, no
// duplicate materials). Not a public header: tiny_gltf.h stays out of
// everything but the export.
#pragma once
#include <tiny_gltf.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace facet::gltf_detail {

using Points3f = std::vector<Eigen::Vector3f>;
using Rgb8 = std::array<uint8_t, 3>;

// Material look: colour as sRGB (what a person picks; stored linear, as glTF
// wants), alpha < 1 blends, unlit uses KHR_materials_unlit (lines, frusta,
// points: their colour is a label, not a surface to shade).
struct Look {
  Eigen::Vector3f srgb = Eigen::Vector3f::Constant(0.7f);
  float alpha = 1;
  bool unlit = false;
};

class GltfBuilder {
 public:
  GltfBuilder();

  // A node under `parent` (-1: a root of the scene); returns its index.
  int addNode(tinygltf::Node node, int parent);
  tinygltf::Node& node(int index) { return model_.nodes[size_t(index)]; }

  // Accessors over new buffer views. positions() records min/max (required
  // for POSITION); colours() stores normalised RGB bytes with a 4-byte stride
  // (vertex elements must start 4-byte aligned); indices() are 16-bit when
  // they fit, else 32-bit.
  int positions(const Points3f& p);
  int normals(const Points3f& n);
  int colours(const std::vector<Rgb8>& rgb);
  int indices(const std::vector<uint32_t>& idx);

  int material(const Look& look);
  // One primitive of a mesh: mode TINYGLTF_MODE_*, accessor indices (-1:
  // none; no indices draws the positions in order).
  struct Prim {
    int mode = TINYGLTF_MODE_TRIANGLES;
    int position = -1, indices = -1, material = -1, normal = -1, colour = -1;
    tinygltf::Value extras;
  };
  int mesh(const std::string& name, std::vector<Prim> prims);

  // Serialises (.glb when `binary`, else .gltf with the buffer embedded as a
  // data URI) and writes atomically; throws InputError naming `path`.
  void write(const std::filesystem::path& path, bool binary);

  const tinygltf::Model& model() const { return model_; }

 private:
  int view(const void* data, size_t bytes, int target, int stride);
  int accessor(int view, int component, int type, size_t count, bool normalized = false);

  tinygltf::Model model_;
  std::map<std::array<float, 5>, int> materials_;
};

// tinygltf::Value makers with exact types (its constructors are explicit and
// a size_t would be ambiguous). Non-finite numbers become null, which the
// serialiser leaves out (JSON has no NaN).
tinygltf::Value jInt(long long v);
tinygltf::Value jNum(double v);
tinygltf::Value jBool(bool v);
tinygltf::Value jStr(const std::string& v);
tinygltf::Value jVec(const double* v, size_t n);
tinygltf::Value jStrings(const std::vector<std::string>& v);
tinygltf::Value jInts(const std::vector<int>& v);

// sRGB (0..1) -> linear, as glTF's baseColorFactor is linear.
float srgbToLinear(float c);

}  // namespace facet::gltf_detail
