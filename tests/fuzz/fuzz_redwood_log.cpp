// libFuzzer target: readRedwoodLog (Redwood / Open3D .log trajectories).
#include <cmath>

#include "core/text_formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  facet::fuzz::expectOnlyInputError([&] {
    auto in = facet::fuzz::stream(data, size);
    for (const auto& [id, T] : facet::readRedwoodLog(in, "fuzz-input"))
      if (id < 0 || !T.matrix().allFinite() || !(std::abs(T.linear().determinant() - 1) < 1e-6))
        __builtin_trap();
  });
  return 0;
}
