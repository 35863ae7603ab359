#include "maps/base64.h"

#include <array>

namespace facet::maps {

namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

// 6-bit value of each byte, or -1 for bytes outside the alphabet.
constexpr std::array<int8_t, 256> decodeTable() {
  std::array<int8_t, 256> t{};
  for (int8_t& v : t) v = -1;
  for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(kAlphabet[i])] = int8_t(i);
  return t;
}
constexpr std::array<int8_t, 256> kDecode = decodeTable();

std::string describe(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (u >= 0x21 && u < 0x7F) return std::string("character '") + c + "'";
  static const char* hex = "0123456789ABCDEF";
  return std::string("byte 0x") + hex[u >> 4] + hex[u & 15];
}

}  // namespace

std::string encodeBase64(const std::vector<uint8_t>& bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const uint32_t v = uint32_t(bytes[i]) << 16 | uint32_t(bytes[i + 1]) << 8 | bytes[i + 2];
    for (int shift = 18; shift >= 0; shift -= 6) out.push_back(kAlphabet[(v >> shift) & 63]);
  }
  const size_t rest = bytes.size() - i;  // 0, 1 or 2 bytes make 0, 2 or 3 characters and padding
  if (rest > 0) {
    const uint32_t v = uint32_t(bytes[i]) << 16 | (rest == 2 ? uint32_t(bytes[i + 1]) << 8 : 0u);
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(rest == 2 ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

bool decodeBase64(std::string_view text, std::vector<uint8_t>* bytes, std::string* problem) {
  bytes->clear();
  if (text.size() % 4 != 0) {
    *problem = "length " + std::to_string(text.size()) + " is not a multiple of 4 (truncated base64?)";
    return false;
  }
  size_t padding = 0;
  if (!text.empty() && text.back() == '=') padding = text[text.size() - 2] == '=' ? 2 : 1;
  bytes->reserve(text.size() / 4 * 3);
  for (size_t i = 0; i < text.size(); i += 4) {
    const bool last = i + 4 == text.size();
    const size_t digits = last ? 4 - padding : 4;
    uint32_t v = 0;
    for (size_t k = 0; k < 4; ++k) {
      const char c = text[i + k];
      const int d = k < digits ? kDecode[static_cast<unsigned char>(c)] : 0;
      if (d < 0) {
        *problem = describe(c) + " at offset " + std::to_string(i + k) +
                   (c == '=' ? " is padding before the end" : " is not base64");
        return false;
      }
      v = v << 6 | uint32_t(d);
    }
    const size_t n = digits - 1;  // 4 digits: 3 bytes, 3: 2, 2: 1
    // Bits below the last byte must be zero, or two texts would decode to the same bytes.
    if (n < 3 && (v & ((1u << (8 * (3 - n))) - 1)) != 0) {
      *problem = "the bits after the last byte are not zero (not canonical base64)";
      return false;
    }
    for (size_t k = 0; k < n; ++k) bytes->push_back(uint8_t(v >> (16 - 8 * k)));
  }
  return true;
}

}  // namespace facet::maps
