// The localisation debugger's state as a plain model: a query (the studio's
// current frame, or the first frame of a recording or depth image given by
// path) localised against a snapshot of the open map with the session's
// parameters, in the background through the studio's JobRunner; the ranked
// hypotheses and which one is selected; the query's colour and segment
// label images for drawing; and, when the query has a ground-truth pose and
// the map has poses, which hypotheses are correct, where the first correct
// one ranked and why the local model that should have won did not match
// all its features (core/recognition/explain.h).
//
// The localise panel changes it only through the commands below; they never
// throw: a refused or failed command leaves the shown result as it was and
// says why in lastMessage(). No ImGui and no GL here.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/recognition/explain.h"
#include "core/recognition/hypothesis.h"
#include "core/recognition/local_model.h"
#include "core/recording.h"

namespace facet::ui {

class StudioModel;

// The panel's detail tabs for the selected hypothesis (part of the model so
// scripts and tests can show one).
enum class LocaliseTab { Terms, Images, Similarity, GroundTruth };

// Everything one localisation produced; immutable once made (the job makes
// it on the worker, the UI thread only reads it).
struct LocalizeOutcome {
  std::string query_name;    // "frame-000040 of /data/7scenes-redkitchen-seq01"
  std::shared_ptr<const recognition::Map> map;  // the snapshot localised against
  recognition::LocalModel query;
  cv::Mat color_bgr;  // CV_8UC3 on the depth grid (empty: no colour)
  cv::Mat labels;     // CV_32SC1 segment index per depth pixel, -1 none
  std::vector<int> surface_segment;  // per query surface: its label in `labels` (-1: not found)
  recognition::RecognitionResult result;
  double processing_ms = 0;
  // Ground truth (when the query has a pose and the map poses_known).
  std::optional<Eigen::Isometry3d> T_map_query_gt;
  std::optional<recognition::GroundTruthCheck> truth;
  // The model that should have won, explained under the ground-truth pose.
  std::optional<recognition::PoseExplanation> expected;
};

class StudioLocalize {
 public:
  StudioLocalize();
  ~StudioLocalize();

  // --- commands -----------------------------------------------------------
  // Localises the studio's current frame against its open map (a job).
  // Refused (false, message) without a map, a frame, with a frame from
  // another camera than the map's, or while another job runs.
  bool localizeCurrentFrame(StudioModel& model);
  // Opens `path` as a recording (or a depth image beside its colour image)
  // and localises its first frame; checks happen on the worker, a failure
  // arrives as the job's message and leaves the shown result.
  bool localizeFile(StudioModel& model, const std::filesystem::path& path, const RecordingOptions& options = {});
  // Localises the shown result's query again (the parameters or the map changed).
  bool rerun(StudioModel& model);
  // True when a result is shown, no job runs, and the session's parameters
  // or the map changed since it was computed: the panel then calls rerun().
  bool needsRerun(const StudioModel& model) const;
  // UI thread, once per frame: notices a job of ours that ended without a
  // result (cancelled) and says so in lastMessage().
  void update(const StudioModel& model);
  // Selection of a ranked hypothesis (0 = the best), clamped.
  void select(int rank);
  void next() { select(selected_ + 1); }
  void previous() { select(selected_ - 1); }
  void clear();
  void showTab(LocaliseTab tab) { tab_ = tab; }

  // --- queries ------------------------------------------------------------
  bool hasResult() const { return outcome_ != nullptr; }
  const LocalizeOutcome* outcome() const { return outcome_.get(); }
  const recognition::RecognitionResult* result() const { return outcome_ ? &outcome_->result : nullptr; }
  const recognition::Map* resultMap() const { return outcome_ ? outcome_->map.get() : nullptr; }
  // For the 3-D view: the query's features (in its camera frame), the
  // selected hypothesis (T_model_query) and its local model's id (-1: none).
  const recognition::LocalModel* query() const { return outcome_ ? &outcome_->query : nullptr; }
  const recognition::Hypothesis* selectedHypothesis() const;
  int selectedModelId() const;
  int selectedIndex() const { return selected_; }
  size_t hypothesisCount() const { return outcome_ ? outcome_->result.ranked.size() : 0; }
  // Changes whenever the result or the selection changes.
  uint64_t version() const { return version_; }
  // True while this model's job runs.
  bool running(const StudioModel& model) const;
  LocaliseTab tab() const { return tab_; }
  const std::string& lastMessage() const { return message_; }
  bool lastFailed() const { return failed_; }
  // Descriptor similarity of the query's surfaces x the selected
  // hypothesis's local model's surfaces (row-major, -1: no histograms);
  // cached per selection.
  const std::vector<float>& selectedSimilarity() const;

 private:
  struct Query;
  bool start(StudioModel& model, std::shared_ptr<const Query> query);
  bool fail(const std::string& message);

  std::shared_ptr<const LocalizeOutcome> outcome_;
  std::shared_ptr<const Query> shown_query_;  // what outcome_ answers (rerun() repeats it)
  int selected_ = 0;
  LocaliseTab tab_ = LocaliseTab::Terms;
  uint64_t version_ = 0;
  uint64_t params_version_ = 0, map_version_ = 0;  // of the shown result
  bool job_running_ = false;
  std::string message_;
  bool failed_ = false;
  bool pending_ = false;  // our job was started and its outcome is not known yet
  mutable std::vector<float> similarity_;
  mutable uint64_t similarity_version_ = ~uint64_t(0);
};

// Pictures of the selected hypothesis (CPU only, for the panel's textures).
// The k-th matched pair gets matchColorBgr(k) on both sides.
cv::Vec3b matchColorBgr(int k);
// The query colour image (grey when it has none) with every segment of a
// matched query surface tinted in its pair's colour, others greyed.
cv::Mat tintedQueryImage(const LocalizeOutcome& o, const recognition::Hypothesis* h);
// The local model's thumbnail with its surfaces' outlines projected through
// the map camera scaled to the thumbnail: matched ones filled in their
// pair's colour, the others outlined grey. Empty when the model has no
// thumbnail.
cv::Mat modelImage(const recognition::Map& map, int model_index, const recognition::Hypothesis* h);

}  // namespace facet::ui
