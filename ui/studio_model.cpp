#include "ui/studio_model.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace facet::ui {

StudioModel::StudioModel(StudioModelOptions options) : options_(options) {
  playback_fps_ = options_.default_fps;
}

StudioModel::~StudioModel() = default;

bool StudioModel::openRecording(const std::filesystem::path& path, const RecordingOptions& options) {
  requested_path_ = path;
  requested_options_ = options;
  std::unique_ptr<Recording> opened;
  try {
    if (path.empty()) throw InputError("", "no recording path given");
    opened = facet::openRecording(path, options);
  } catch (const InputError& e) {
    open_error_ = e.what();
    return false;
  } catch (const std::exception& e) {
    // Not the user's fault, but the studio keeps running and says so.
    open_error_ = std::string("internal error while opening: ") + e.what();
    return false;
  }
  recording_ = std::move(opened);
  back_projector_ = std::make_unique<BackProjector>(recording_->calibration());
  open_error_.clear();
  playing_ = false;
  play_clock_s_ = 0;
  // The recording's own rate, so playback runs at the speed it was taken.
  playback_fps_ = options_.default_fps;
  const auto& frames = recording_->frames();
  if (frames.size() > 1) {
    const double span_s = frames.back().timestamp_s - frames.front().timestamp_s;
    if (span_s > 0) playback_fps_ = std::clamp(double(frames.size() - 1) / span_s, 1.0, 120.0);
  }
  ++recording_version_;
  frame_index_ = 0;
  loadCurrentFrame();
  return true;
}

bool StudioModel::setParam(const std::string& name, double value, std::string* error) {
  try {
    if (params_.get(name) == value) return true;
    params_.set(name, value);
  } catch (const std::exception& e) {
    if (error) *error = e.what();
    return false;
  }
  ++params_version_;
  params_origin_.clear();
  return true;
}

void StudioModel::sync() {
  if (map_.openedVersion() == synced_map_opened_) return;
  synced_map_opened_ = map_.openedVersion();
  const recognition::Map* m = map_.map();
  // Closing a map, or one that stored no build values (made by hand, or by
  // an older Facet), keeps the values in use.
  if (!m || m->params.empty()) return;
  resetParams(m->params);
  params_origin_ = "the values of map " + map_.path().filename().string();
}

void StudioModel::resetParams(const std::vector<std::pair<std::string, double>>& overrides) {
  ParamSet fresh;
  for (const auto& [name, value] : overrides) {
    try {
      fresh.set(name, value);
    } catch (const std::exception&) {
      // A value of an older registry (renamed or out of today's range): keep the default.
    }
  }
  params_ = fresh;
  ++params_version_;
  params_origin_ = overrides.empty() ? "defaults" : "the given values";
}

void StudioModel::setFrame(long index) {
  if (!recording_) return;
  const long last = long(recording_->size()) - 1;
  const size_t clamped = size_t(std::clamp(index, 0L, last));
  if (clamped == frame_index_ && (frame_ || !frame_error_.empty())) return;
  frame_index_ = clamped;
  loadCurrentFrame();
}

void StudioModel::step(int delta) { setFrame(long(frame_index_) + delta); }

void StudioModel::togglePlay() { setPlaying(!playing_); }

void StudioModel::setPlaying(bool playing) {
  playing_ = playing && recording_ && recording_->size() > 1;
  play_clock_s_ = 0;
}

void StudioModel::tick(double elapsed_s) {
  if (!playing_ || !recording_) return;
  play_clock_s_ += std::max(0.0, elapsed_s);
  const double period_s = 1.0 / playback_fps_;
  if (play_clock_s_ < period_s) return;
  // Keep only the remainder of one period: a slow load must not queue steps.
  play_clock_s_ = std::fmod(play_clock_s_, period_s);
  setFrame(frame_index_ + 1 < recording_->size() ? long(frame_index_) + 1 : 0);
}

void StudioModel::loadCurrentFrame() {
  frame_.reset();
  frame_error_.clear();
  geometry_.clear();
  cloud_ = OrganizedCloud();
  ++frame_version_;
  try {
    auto frame = std::make_unique<Frame>(recording_->load(frame_index_));
    back_projector_->run(frame->depth_raw, &cloud_);
    // A stride in u and v divides the point count by its square.
    const int max_points = std::max(1, options_.max_view_points);
    view_stride_ = std::max(1, int(std::ceil(std::sqrt(double(cloud_.valid_count) / max_points))));
    const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
    render::appendCloud(cloud_, frame->color_registered, I, view_stride_, &geometry_);
    render::appendFrustum(recording_->calibration().depth, I, options_.frustum_depth_m,
                          cv::Vec3b(255, 200, 40), &geometry_);
    render::appendAxes(I, options_.axes_length_m, &geometry_);
    frame_ = std::move(frame);
  } catch (const std::exception& e) {
    frame_error_ = e.what();
    geometry_.clear();
    cloud_ = OrganizedCloud();
  }
}

}  // namespace facet::ui
