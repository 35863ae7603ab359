// libFuzzer target: readCalibrationJson (Facet calibration JSON), and the
// writer: whatever is accepted must write and read back to the same values.
#include <sstream>

#include "core/text_formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  facet::fuzz::expectOnlyInputError([&] {
    auto in = facet::fuzz::stream(data, size);
    const facet::RgbdCalibration c = facet::readCalibrationJson(in, "fuzz-input", facet::RgbdCalibration{});
    c.check("accepted calibration");
    std::stringstream out;
    facet::writeCalibrationJson(out, c);
    const facet::RgbdCalibration back = facet::readCalibrationJson(out, "fuzz-input (written back)", c);
    if (back.depth != c.depth || back.color != c.color || back.depth_units_per_m != c.depth_units_per_m ||
        !back.T_color_depth.isApprox(c.T_color_depth, 1e-9))
      __builtin_trap();
  });
  return 0;
}
