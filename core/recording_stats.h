// Summary statistics over a recording's depth images, for `facet info`.
#pragma once

#include <cstddef>
#include <functional>

#include "core/recording.h"

namespace facet {

struct DepthStats {
  size_t frames_scanned = 0;
  int min_raw = 0;  // over valid readings only
  int max_raw = 0;
  int median_raw = 0;
  double valid_fraction = 0;  // valid pixels / all pixels scanned
  double min_m = 0, max_m = 0, median_m = 0;
};

// Progress callback: (frames done, frames total). Called from the calling
// thread only.
using ProgressFn = std::function<void(size_t, size_t)>;

// Scans every `stride`-th frame on `threads` threads (frames are independent).
DepthStats scanDepthStats(const Recording& rec, size_t stride = 1, int threads = 2,
                          const ProgressFn& progress = {});

}  // namespace facet
