// libFuzzer target: readMapJson (the map JSON, maps/map_json.h). Only
// InputError may escape; a document that reads must export (the writer
// accepts what the reader does) and export again to the same text after a
// second import (nothing is lost or changed on the way).
#include <sstream>
#include <string>

#include "fuzz_common.h"
#include "maps/map_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  facet::fuzz::expectOnlyInputError([&] {
    auto in = facet::fuzz::stream(data, size);
    const facet::recognition::Map map = facet::maps::readMapJson(in, "fuzz-input");
    // An InputError from here on lacks "fuzz-input": expectOnlyInputError traps.
    const std::string text = facet::maps::mapToJson(map, "export");
    std::istringstream again(text);
    const facet::recognition::Map back = facet::maps::readMapJson(again, "re-import");
    if (facet::maps::mapToJson(back, "export again") != text) __builtin_trap();
  });
  return 0;
}
