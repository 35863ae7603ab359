// Base64 (RFC 4648 section 4: the standard alphabet, '=' padding, no line
// breaks), for binary blobs inside JSON (maps/map_json.h: the thumbnail).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace facet::maps {

std::string encodeBase64(const std::vector<uint8_t>& bytes);

// Decodes canonical base64 only: a length that is a multiple of 4, padding
// only at the end, no whitespace and zero bits after the last byte (so that
// decoding and encoding again gives the same text). On failure returns false
// and sets `problem` to one sentence ("character '*' at offset 5 is not
// base64").
bool decodeBase64(std::string_view text, std::vector<uint8_t>* bytes, std::string* problem);

}  // namespace facet::maps
