// Building a Map from an RGB-D recording: which frames become local models
// (keyframes by motion when the recording has poses, every N frames
// otherwise, or a given list), their features, and the fusion of frames
// taken from one viewpoint into one local model.
#pragma once
#include <functional>
#include <string>
#include <vector>
#include "core/keyframes.h"
#include "core/params.h"
#include "core/recognition/local_model.h"
#include "core/recognition/model_builder.h"
#include "core/recording.h"

namespace facet::recognition {

struct MapBuildOptions {
  // auto: keyframes when every frame has a pose, else every_n; keyframes;
  // every (every_n-th frame); list (`frames`).
  std::string selection = "auto";
  KeyframeOptions keyframes;
  int every_n = 30;
  std::vector<int> frames;  // selection "list", or a range limit for the others (empty: all)
  int first = 0, last = -1;  // frame range considered (last -1: to the end)
  // Selected frames whose camera centres lie within this of the first frame
  // of the current local model are fused into it (one viewpoint, another
  // viewing angle; needs poses). 0: never fuse.
  double fuse_radius_m = 0.05;
  // Gravity in the recording's world frame (zero: unknown). With poses, each
  // local model gets it in its own frame (LocalModel::gravity).
  Eigen::Vector3d gravity_world = Eigen::Vector3d::Zero();
  int threads = 2;
};

// The frames (indices into rec) the options select, grouped into local
// models (each group's first frame is the reference). Throws InputError
// naming the recording when the selection is impossible (keyframes without
// poses, a listed frame out of range, nothing selected).
std::vector<std::vector<int>> selectMapFrames(const Recording& rec, const MapBuildOptions& options);

using BuildProgress = std::function<void(size_t done, size_t total)>;

// Processes the selected frames (options.threads at once) and fuses the
// groups. T_map_model is the reference frame's pose (identity without
// poses; Map::poses_known says which).
Map buildMap(const Recording& rec, const FrameProcessorOptions& processing, const MapBuildOptions& options,
             const BuildProgress& progress = {});

// The parameter values that shape a map's local models (the planes, lines
// and descriptors groups and the per-model feature limits), defaults
// included, as a map stores them: the map stays reproducible when a later
// Facet changes a default. `facet map build` and the studio's builder both
// store these.
std::vector<std::pair<std::string, double>> mapBuildParams(const ParamSet& params);

// One local model from the given frames of `rec` (one viewpoint, several
// viewing angles: fused into the first frame's frame through the poses; all
// frames need poses when there are several). T_map_model is the first
// frame's pose (identity without one). Throws InputError naming the
// recording for a frame out of range or missing poses.
LocalModel buildLocalModel(const Recording& rec, const FrameProcessorOptions& processing, const std::vector<int>& frames,
                           const Eigen::Vector3d& gravity_world = Eigen::Vector3d::Zero());

}  // namespace facet::recognition
