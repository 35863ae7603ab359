#include "maps/gltf_builder.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace facet::gltf_detail {

GltfBuilder::GltfBuilder() {
  model_.asset.version = "2.0";
  model_.asset.generator = "Facet (tinygltf)";
  model_.buffers.emplace_back();
  model_.scenes.emplace_back();
  model_.defaultScene = 0;
}

int GltfBuilder::addNode(tinygltf::Node node, int parent) {
  const int index = int(model_.nodes.size());
  model_.nodes.push_back(std::move(node));
  if (parent < 0)
    model_.scenes[0].nodes.push_back(index);
  else
    model_.nodes[size_t(parent)].children.push_back(index);
  return index;
}

int GltfBuilder::view(const void* data, size_t bytes, int target, int stride) {
  auto& buf = model_.buffers[0].data;
  // Every view starts 4-byte aligned, so any accessor of floats, uint32 or
  // 4-byte-strided colours in it is aligned too.
  buf.resize((buf.size() + 3) & ~size_t(3), 0);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = buf.size();
  v.byteLength = bytes;
  v.byteStride = size_t(stride);
  v.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + bytes);
  model_.bufferViews.push_back(v);
  return int(model_.bufferViews.size()) - 1;
}

int GltfBuilder::accessor(int view_index, int component, int type, size_t count, bool normalized) {
  tinygltf::Accessor a;
  a.bufferView = view_index;
  a.byteOffset = 0;
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.normalized = normalized;
  model_.accessors.push_back(a);
  return int(model_.accessors.size()) - 1;
}

int GltfBuilder::positions(const Points3f& p) {
  std::vector<float> flat;
  flat.reserve(3 * p.size());
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY), hi = -lo;
  for (const auto& q : p) {
    flat.insert(flat.end(), {q.x(), q.y(), q.z()});
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  const int a = accessor(view(flat.data(), flat.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER, 0),
                         TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, p.size());
  // The floats as written (a float is exact in a double), so the validator's
  // exact comparison of min/max with the data holds.
  model_.accessors[size_t(a)].minValues = {lo.x(), lo.y(), lo.z()};
  model_.accessors[size_t(a)].maxValues = {hi.x(), hi.y(), hi.z()};
  return a;
}

int GltfBuilder::normals(const Points3f& n) {
  std::vector<float> flat;
  flat.reserve(3 * n.size());
  for (const auto& q : n) {
    const Eigen::Vector3f u = q.normalized();
    flat.insert(flat.end(), {u.x(), u.y(), u.z()});
  }
  return accessor(view(flat.data(), flat.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER, 0), TINYGLTF_COMPONENT_TYPE_FLOAT,
                  TINYGLTF_TYPE_VEC3, n.size());
}

int GltfBuilder::colours(const std::vector<Rgb8>& rgb) {
  std::vector<uint8_t> flat(4 * rgb.size(), 0);
  for (size_t i = 0; i < rgb.size(); ++i) std::memcpy(&flat[4 * i], rgb[i].data(), 3);
  return accessor(view(flat.data(), flat.size(), TINYGLTF_TARGET_ARRAY_BUFFER, 4),
                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC3, rgb.size(), true);
}

int GltfBuilder::indices(const std::vector<uint32_t>& idx) {
  // 16-bit when they fit (nearly every segment): half the bytes. 65535 is
  // the primitive-restart value, which glTF forbids as an index.
  if (std::all_of(idx.begin(), idx.end(), [](uint32_t i) { return i < 65535; })) {
    const std::vector<uint16_t> small(idx.begin(), idx.end());
    return accessor(view(small.data(), small.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, 0),
                    TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, idx.size());
  }
  return accessor(view(idx.data(), idx.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, 0),
                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, idx.size());
}

int GltfBuilder::material(const Look& look) {
  const std::array<float, 5> key{look.srgb.x(), look.srgb.y(), look.srgb.z(), look.alpha, look.unlit ? 1.f : 0.f};
  const auto it = materials_.find(key);
  if (it != materials_.end()) return it->second;
  tinygltf::Material m;
  char name[64];
  std::snprintf(name, sizeof name, "%s #%02x%02x%02x%s", look.unlit ? "unlit" : "lit",
                unsigned(std::lround(255 * look.srgb.x())), unsigned(std::lround(255 * look.srgb.y())),
                unsigned(std::lround(255 * look.srgb.z())), look.alpha < 1 ? " translucent" : "");
  m.name = name;
  m.pbrMetallicRoughness.baseColorFactor = {srgbToLinear(look.srgb.x()), srgbToLinear(look.srgb.y()),
                                            srgbToLinear(look.srgb.z()), look.alpha};
  // Matte: a plane segment is not a mirror; also the unlit extension's
  // recommended fallback for viewers without it.
  m.pbrMetallicRoughness.metallicFactor = 0;
  m.pbrMetallicRoughness.roughnessFactor = 1;
  m.doubleSided = true;  // a segment is seen from either side in a viewer
  if (look.alpha < 1) m.alphaMode = "BLEND";
  if (look.unlit) {
    m.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object{});
    if (model_.extensionsUsed.empty()) model_.extensionsUsed.push_back("KHR_materials_unlit");
  }
  model_.materials.push_back(m);
  const int index = int(model_.materials.size()) - 1;
  materials_[key] = index;
  return index;
}

int GltfBuilder::mesh(const std::string& name, std::vector<Prim> prims) {
  tinygltf::Mesh m;
  m.name = name;
  for (auto& q : prims) {
    tinygltf::Primitive p;
    p.mode = q.mode;
    p.attributes["POSITION"] = q.position;
    if (q.normal >= 0) p.attributes["NORMAL"] = q.normal;
    if (q.colour >= 0) p.attributes["COLOR_0"] = q.colour;
    p.indices = q.indices;
    p.material = q.material;
    p.extras = std::move(q.extras);
    m.primitives.push_back(std::move(p));
  }
  model_.meshes.push_back(std::move(m));
  return int(model_.meshes.size()) - 1;
}

void GltfBuilder::write(const std::filesystem::path& path, bool binary) {
  tinygltf::Model out = model_;
  // An empty buffer (a map without geometry) is invalid (byteLength >= 1).
  if (out.buffers[0].data.empty()) out.buffers.clear();
  tinygltf::TinyGLTF writer;
  std::ostringstream os;
  if (!writer.WriteGltfSceneToStream(&out, os, /*prettyPrint=*/!binary, binary) || !os)
    throw InputError(path, "cannot serialise the glTF model");
  writeFileAtomically(path, os.str());
}

tinygltf::Value jInt(long long v) { return tinygltf::Value(int(v)); }
tinygltf::Value jNum(double v) { return std::isfinite(v) ? tinygltf::Value(v) : tinygltf::Value(); }
tinygltf::Value jBool(bool v) { return tinygltf::Value(v); }
tinygltf::Value jStr(const std::string& v) { return tinygltf::Value(v); }

tinygltf::Value jVec(const double* v, size_t n) {
  tinygltf::Value::Array a;
  for (size_t i = 0; i < n; ++i) a.push_back(jNum(v[i]));
  return tinygltf::Value(std::move(a));
}

// tinygltf writes an empty array as null: leave the key out instead.
tinygltf::Value jStrings(const std::vector<std::string>& v) {
  if (v.empty()) return {};
  tinygltf::Value::Array a;
  for (const auto& s : v) a.push_back(jStr(s));
  return tinygltf::Value(std::move(a));
}

tinygltf::Value jInts(const std::vector<int>& v) {
  if (v.empty()) return {};
  tinygltf::Value::Array a;
  for (int x : v) a.push_back(jInt(x));
  return tinygltf::Value(std::move(a));
}

float srgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

}  // namespace facet::gltf_detail
