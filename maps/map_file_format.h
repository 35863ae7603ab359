// The byte-level pieces of the map file (layout: maps/map_file.h): the
// CRC-32, little-endian field writers and a bounds-checked reader. Internal
// to the maps library (map_file.cpp, map_codec.cpp, map_database.cpp), its
// tests and its fuzz target.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "core/error.h"
#include "core/recognition/local_model.h"

namespace facet::maps::format {

inline constexpr char kMagic[8] = {'F', 'A', 'C', 'E', 'T', 'M', 'A', 'P'};
inline constexpr size_t kHeaderBytes = 8 + 4 + 8 + 4;  // magic, version, payload length, CRC

// Smallest encodings of one element, so that a count read from the file can
// be checked against the bytes left before anything is allocated for it.
// Format version 2 (the one written); the v1 sizes are for reading old files.
inline constexpr uint64_t kParamMinBytes = 4 + 8;  // empty name, value
inline constexpr uint64_t kPoseBytes = 12 * sizeof(double);
inline constexpr uint64_t kSourceMinBytes = 4 + kPoseBytes;  // empty name, pose
inline constexpr uint64_t kTagMinBytes = 4;                  // empty string
// id, name, pose, sources, notes, tags, edited_utc, gravity, surfaces, lines, thumbnail
inline constexpr uint64_t kModelMinBytes = 4 + 4 + kPoseBytes + 4 + 4 + 4 + 4 + 3 * 8 + 4 + 4 + 4;
// 31 f64, pixels, empty histogram, no samples, no outline, no triangles, mean_rgb, ignored, label
inline constexpr uint64_t kSurfaceMinBytes = 31 * 8 + 4 + 4 + 4 + 4 + 4 + 4 + 3 * 4 + 1 + 4;
inline constexpr uint64_t kSampleBytes = 3 * 4;  // f32 x3 (also an outline vertex)
inline constexpr uint64_t kIndexBytes = 4;       // u32 outline triangle corner
inline constexpr uint64_t kCellBytes = 4 + 4;    // u32 cell + f32 weight
inline constexpr uint64_t kLineMinBytes = 28 * 8 + 4 + 4 + 1 + 4;  // ..., ignored, empty label
inline constexpr uint64_t kV1ModelMinBytes = 4 + 4 + kPoseBytes + 4 + 4 + 3 * 8 + 4 + 4;
inline constexpr uint64_t kV1SurfaceMinBytes = 31 * 8 + 4 + 4 + 4 + 4;
inline constexpr uint64_t kV1LineBytes = 28 * 8 + 4 + 4;

namespace detail {
// Slicing-by-8 tables: kCrcTables[0] is the classic byte table, [k] the CRC
// of a byte followed by k zero bytes; 8 bytes per step instead of 1 (a map
// database checks ~100 MB of blobs when it loads 1000 local models).
constexpr std::array<std::array<uint32_t, 256>, 8> crcTables() {
  std::array<std::array<uint32_t, 256>, 8> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[0][i] = c;
  }
  for (uint32_t i = 0; i < 256; ++i)
    for (int k = 1; k < 8; ++k) t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xFFu];
  return t;
}
inline constexpr std::array<std::array<uint32_t, 256>, 8> kCrcTables = crcTables();
}  // namespace detail

// zlib's crc32(): crc32(crc32(0, a), b) == crc32(0, a + b).
inline uint32_t crc32(const void* data, size_t size, uint32_t crc = 0) {
  const auto* p = static_cast<const unsigned char*>(data);
  const auto& t = detail::kCrcTables;
  crc = ~crc;
  for (; size >= 8; size -= 8, p += 8) {
    const uint32_t lo = crc ^ (uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24);
    crc = t[7][lo & 0xFFu] ^ t[6][(lo >> 8) & 0xFFu] ^ t[5][(lo >> 16) & 0xFFu] ^ t[4][lo >> 24] ^ t[3][p[4]] ^
          t[2][p[5]] ^ t[1][p[6]] ^ t[0][p[7]];
  }
  for (; size > 0; --size, ++p) crc = t[0][(crc ^ *p) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

// Appends little-endian fields to a string, whatever the host's byte order.
class ByteWriter {
 public:
  explicit ByteWriter(std::string* out) : out_(out) {}
  void u8(uint8_t v) { le(v, 1); }
  void u32(uint32_t v) { le(v, 4); }
  void i32(int32_t v) { le(static_cast<uint32_t>(v), 4); }
  void u64(uint64_t v) { le(v, 8); }
  void f32(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    le(bits, 4);
  }
  void f64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, 8);
    le(bits, 8);
  }
  void str(const std::string& s) {
    u32(static_cast<uint32_t>(s.size()));
    out_->append(s);
  }
  void bytes(const char* p, size_t n) { out_->append(p, n); }
  template <typename Derived>
  void f64s(const Eigen::DenseBase<Derived>& m) {  // row-major
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c) f64(m(r, c));
  }
  void pose(const Eigen::Isometry3d& T) { f64s(T.matrix().topRows<3>()); }

 private:
  void le(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_->push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
  }
  std::string* out_;
};

// Reads fields from a payload held in memory. Running past its end throws
// InputError(name, "corrupt: ... ends inside <context>"): after a matching
// checksum that means the length field and the content disagree.
class ByteReader {
 public:
  ByteReader(std::string_view bytes, const std::string& name) : bytes_(bytes), name_(name) {}
  uint8_t u8() { return static_cast<uint8_t>(le(1)); }
  uint32_t u32() { return static_cast<uint32_t>(le(4)); }
  int32_t i32() {
    const uint32_t u = u32();
    int32_t v;
    std::memcpy(&v, &u, 4);  // two's complement without implementation-defined casts
    return v;
  }
  uint64_t u64() { return le(8); }
  float f32() {
    const uint32_t bits = u32();
    float v;
    std::memcpy(&v, &bits, 4);
    return v;
  }
  double f64() {
    const uint64_t bits = u64();
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
  std::string str(const char* what) {
    const uint32_t n = u32();
    if (n > remaining())
      fail("corrupt: " + context_ + ": " + what + " of " + std::to_string(n) + " bytes, but only " +
           std::to_string(remaining()) + " bytes are left");
    std::string s(bytes_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  // A u32 count of elements of at least `min_bytes` each, checked against the
  // bytes left ("corrupt: local model 3 has 4000000000 surfaces ...").
  uint32_t count(uint64_t min_bytes, const char* what) {
    const uint32_t n = u32();
    if (uint64_t(n) * min_bytes > remaining())
      fail("corrupt: " + context_ + " has " + std::to_string(n) + " " + what + ", more than the " +
           std::to_string(remaining()) + " bytes left can hold");
    return n;
  }
  template <typename Derived>
  void f64s(Eigen::DenseBase<Derived>& m) {  // row-major
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c) m(r, c) = f64();
  }
  Eigen::Isometry3d pose() {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    Eigen::Matrix<double, 3, 4> top;
    f64s(top);
    T.matrix().topRows<3>() = top;
    return T;
  }
  size_t remaining() const { return bytes_.size() - pos_; }
  size_t position() const { return pos_; }
  // What is being read, for messages ("the map header", "local model 3").
  void setContext(std::string c) { context_ = std::move(c); }
  const std::string& context() const { return context_; }
  [[noreturn]] void fail(const std::string& problem) const { throw InputError(name_, problem); }

 private:
  uint64_t le(int n) {
    if (size_t(n) > remaining())
      fail("corrupt: the payload ends inside " + context_ + " (its length field disagrees with its content)");
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= uint64_t(static_cast<unsigned char>(bytes_[pos_ + i])) << (8 * i);
    pos_ += n;
    return v;
  }
  std::string_view bytes_;
  size_t pos_ = 0;
  const std::string& name_;
  std::string context_ = "the map";
};

// The whole file (header and payload) for `map`, without checkMap(): for
// tests and fuzz seeds that need a file holding invalid values.
std::string encodeMapUnchecked(const recognition::Map& map);

// One local model's record as in the payload of format `version` (1 or 2;
// the writer only writes 2), and its reader, which checks the structure
// (counts, lengths, flags 0/1) but not the values (checkLocalModel()).
void encodeModel(const recognition::LocalModel& lm, ByteWriter& w);
recognition::LocalModel decodeModel(ByteReader& r, uint32_t version, const std::string& context);

}  // namespace facet::maps::format
