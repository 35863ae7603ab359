// Per-frame features as JSON (`facet features`): planes with their outlines,
// and 3-D line segments, all in the depth camera frame (metres).
#pragma once

#include <filesystem>
#include <string>

#include "core/features/extractor.h"

namespace facet::maps {

struct FeaturesJsonInfo {
  std::string recording;  // folder or file it came from
  size_t frame = 0;
  std::string name;       // the frame's name in its recording
};

// The JSON text (pretty-printed). Schema: see README "facet features".
std::string featuresToJson(const features::FrameFeatures& f, const FeaturesJsonInfo& info);
// Writes it; throws InputError naming the file when it cannot.
void writeFeaturesJson(const std::filesystem::path& path, const features::FrameFeatures& f,
                       const FeaturesJsonInfo& info);

}  // namespace facet::maps
