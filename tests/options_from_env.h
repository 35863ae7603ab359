// FACET_PLANES_SET="planes.fine_cell_size_px=8 planes.crease_own_bonus=2"
// (any registry group, lines.* too): the feature tests that score the plane
// segmentation (planes_test, lines_synth_test, extractor_test) run with those
// registry values instead of the defaults, to see an option's effect on
// their figures. Their bounds
// stay the defaults', so another option may fail them; that is the point.
#pragma once

#include <cstdlib>
#include <sstream>
#include <string>

#include "core/features/extractor.h"
#include "core/params.h"

namespace facet::test {

inline features::FeatureExtractorOptions featureOptionsFromEnv() {
  ParamSet params;
  if (const char* set = std::getenv("FACET_PLANES_SET")) {
    std::istringstream in(set);
    for (std::string assignment; in >> assignment;) params.setFromString(assignment);
  }
  return features::featureOptionsFromParams(params);
}

}  // namespace facet::test
