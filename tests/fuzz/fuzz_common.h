// Shared by the libFuzzer targets: each feeds the input bytes to one parser's
// stream overload and accepts facet::InputError as the only way to fail.
// Anything else escaping (std::out_of_range, a nlohmann or OpenCV exception,
// a crash, a sanitizer report) is a bug the fuzzer reports.
#pragma once

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "core/error.h"

namespace facet::fuzz {

inline std::istringstream stream(const uint8_t* data, size_t size) {
  return std::istringstream(std::string(reinterpret_cast<const char*>(data), size));
}

template <typename Fn>
void expectOnlyInputError(Fn&& fn) {
  try {
    fn();
  } catch (const facet::InputError& e) {
    // The contract: every message names its source.
    if (std::string(e.what()).find("fuzz-input") == std::string::npos) __builtin_trap();
  }
}

}  // namespace facet::fuzz
