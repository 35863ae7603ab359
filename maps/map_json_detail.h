// Internal to map_json.cpp and map_json_read.cpp (the writer and the reader
// of maps/map_json.h).
#pragma once

#include <cfloat>
#include <cmath>
#include <string>

#include "core/recognition/local_model.h"

namespace facet::maps::json_detail {

// Below this magnitude a double rounds to a finite float (to FLT_MAX at
// worst): 2^128 - 2^103, FLT_MAX plus half its last step. The shortest text
// of FLT_MAX, 3.4028235e+38, lies above FLT_MAX as a double.
inline constexpr double kFloatRoundsFiniteBelow = 3.4028235677973366e38;

// `v` rounded to the nearest float; |v| < kFloatRoundsFiniteBelow. Done by
// hand above FLT_MAX, where a plain conversion leaves the float range.
inline float nearestFloat(double v) {
  if (std::abs(v) > double(FLT_MAX)) return v < 0 ? -FLT_MAX : FLT_MAX;
  return float(v);
}

// Parses and checks a whole JSON map text; InputError(name, ...) only.
recognition::Map mapFromJsonText(const std::string& text, const std::string& name);

// The checks of the display fields (outline, mean colour) that checkMap()
// does not make: InputError(name, prefix + "local model 3 surface 2: ...").
void checkDisplayFields(const recognition::Map& map, const std::string& name, const std::string& prefix);

}  // namespace facet::maps::json_detail
