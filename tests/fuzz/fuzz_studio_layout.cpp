// libFuzzer target: parseLayout (the studio's saved layout file). Any text
// gives a layout within the valid ranges plus, at most, a warning; never an
// exception (a bad layout file must not stop the studio from starting).
#include <string>

#include "fuzz_common.h"
#include "ui/studio_layout_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  facet::ui::StudioLayout layout;
  std::string warning;
  const bool ok = facet::ui::parseLayout(text, "fuzz-input", &layout, &warning);
  if (layout.width_px < 320 || layout.width_px > 8192 || layout.height_px < 240 || layout.height_px > 8192)
    __builtin_trap();
  if (int(layout.left) < 0 || int(layout.left) > 3 || int(layout.right) < 0 || int(layout.right) > 1) __builtin_trap();
  if (!ok && warning.find("fuzz-input") == std::string::npos) __builtin_trap();
  return 0;
}
