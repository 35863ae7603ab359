// libFuzzer target: readTumFileList (TUM rgb.txt / depth.txt).
#include "core/text_formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  facet::fuzz::expectOnlyInputError([&] {
    auto in = facet::fuzz::stream(data, size);
    const auto files = facet::readTumFileList(in, "fuzz-input");
    for (size_t i = 1; i < files.size(); ++i)
      if (files[i].timestamp_s < files[i - 1].timestamp_s) __builtin_trap();  // must be sorted
  });
  return 0;
}
