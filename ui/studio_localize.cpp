// StudioLocalize (studio_localize.h): queries localised in the background,
// the selection of a ranked hypothesis, and the pictures of a selection.
#include "ui/studio_localize.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/error.h"
#include "core/recognition/model_builder.h"
#include "core/recognition/recognizer.h"
#include "ui/studio_model.h"

namespace facet::ui {

namespace fs = std::filesystem;
using recognition::Hypothesis;
using recognition::LocalModel;
using recognition::Map;

namespace {

constexpr const char* kJobTitle = "Localising";

std::string cameraText(const PinholeIntrinsics& c) {
  char text[120];
  std::snprintf(text, sizeof text, "%dx%d (fx %.1f, fy %.1f)", c.width, c.height, c.fx, c.fy);
  return text;
}

// Per query surface, its segment in the label image: makeLocalModel copies
// a segment's centroid and pixel count unchanged, and ranks and cuts the
// surfaces afterwards, so the pair identifies it.
std::vector<int> surfaceSegments(const LocalModel& q, const features::PlaneSegmentation& planes) {
  std::vector<int> out(q.surfaces.size(), -1);
  for (size_t i = 0; i < q.surfaces.size(); ++i)
    for (size_t s = 0; s < planes.segments.size(); ++s) {
      const auto& g = planes.segments[s];
      if (g.pixel_count == q.surfaces[i].pixel_count && (g.centroid_camera_m - q.surfaces[i].centroid_m).norm() < 1e-9) {
        out[i] = int(s);
        break;
      }
    }
  return out;
}

// The folder of a `facet synth bench` set holding `dir` (its manifest.json
// names the generator), or "" when `dir` is not part of one.
fs::path synthBenchRoot(const fs::path& dir) {
  std::error_code ec;
  for (fs::path p = dir; !p.empty() && p != p.root_path(); p = p.parent_path()) {
    const fs::path manifest = p / "manifest.json";
    if (!fs::is_regular_file(manifest, ec)) continue;
    std::ifstream in(manifest);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.find("\"facet synth bench\"") != std::string::npos) return p;
  }
  return {};
}

// Whether the query recording `root`'s ground truth is in the map's frame:
// the map was built from that recording (an empty source: assume so), or
// both are recordings of one synthetic benchmark, which share its world.
bool sameWorldFrame(const std::string& source, const fs::path& root) {
  if (source.empty()) return true;
  std::error_code ec1, ec2;
  const fs::path a = fs::weakly_canonical(source, ec1), b = fs::weakly_canonical(root, ec2);
  if (ec1 || ec2) return false;
  if (a == b) return true;
  const fs::path bench = synthBenchRoot(a);
  return !bench.empty() && bench == synthBenchRoot(b);
}

}  // namespace

// What to localise: a frame already decoded (the studio's current frame)
// or a path to open on the worker.
struct StudioLocalize::Query {
  std::string name;
  std::shared_ptr<const Frame> frame;
  RgbdCalibration calibration;
  fs::path root;  // of the frame's recording
  fs::path path;
  RecordingOptions options;
};

StudioLocalize::StudioLocalize() = default;
StudioLocalize::~StudioLocalize() = default;

bool StudioLocalize::fail(const std::string& message) {
  message_ = message;
  failed_ = true;
  return false;
}

bool StudioLocalize::localizeCurrentFrame(StudioModel& model) {
  if (!model.map().hasMap()) return fail("open a map first (Map tab): there is nothing to localise against");
  const Frame* f = model.frame();
  if (!model.hasRecording() || !f) return fail("no current frame: open a recording first");
  const RgbdCalibration& calib = model.recording()->calibration();
  const Map& map = *model.map().map();
  if (!compatibleDepthCameras(map.camera, calib.depth))
    return fail("the map was built with a " + cameraText(map.camera) + " depth camera, this recording has " +
                cameraText(calib.depth) + ": segments and their noise depend on the camera");
  auto q = std::make_shared<Query>();
  q->name = f->info.name + " of " + model.recording()->root().filename().string();
  q->frame = std::make_shared<const Frame>(*f);  // cv::Mat shares pixels; frames are never written in place
  q->calibration = calib;
  q->root = model.recording()->root();
  return start(model, q);
}

bool StudioLocalize::localizeFile(StudioModel& model, const fs::path& path, const RecordingOptions& options) {
  if (path.empty()) return fail("give the path of a recording folder or a depth image");
  if (!model.map().hasMap()) return fail("open a map first (Map tab): there is nothing to localise against");
  auto q = std::make_shared<Query>();
  q->name = path.filename().string();
  q->path = path;
  q->options = options;
  return start(model, q);
}

bool StudioLocalize::rerun(StudioModel& model) {
  if (!shown_query_) return fail("nothing localised yet");
  if (!model.map().hasMap()) return fail("the map was closed: nothing to localise against");
  return start(model, shown_query_);
}

bool StudioLocalize::needsRerun(const StudioModel& model) const {
  if (!outcome_ || !shown_query_ || model.jobs().busy() || !model.map().hasMap()) return false;
  return params_version_ != model.paramsVersion() || map_version_ != model.map().version();
}

bool StudioLocalize::running(const StudioModel& model) const {
  return model.jobs().busy() && model.jobs().title() == kJobTitle;
}

bool StudioLocalize::start(StudioModel& model, std::shared_ptr<const Query> query) {
  if (model.jobs().busy()) return fail("busy: " + model.jobs().title() + " is running");
  // Attempted versions: a rerun that fails is not retried every UI frame.
  params_version_ = model.paramsVersion();
  map_version_ = model.map().version();
  std::shared_ptr<const Map> map;
  recognition::RecognizerOptions ro;
  recognition::FrameProcessorOptions po;
  try {
    map = std::make_shared<const Map>(*model.map().map());  // the worker reads a copy: edits may follow
    ro = recognition::recognizerOptionsFromParams(model.params());
    po = recognition::frameProcessorOptionsFromParams(model.params(), map->descriptor.empty() ? "none" : map->descriptor);
  } catch (const std::exception& e) {
    return fail(std::string("cannot localise: ") + e.what());
  }
  if (map->models.empty()) return fail("the map has no local models: nothing to recognise");
  po.depth_thumbnail = true;  // the free-space test
  po.map_extras = true;       // the query's outlines, for drawing
  auto work = [this, query, map, ro, po](JobProgress& progress) -> JobRunner::Finish {
    try {
      auto out = std::make_shared<LocalizeOutcome>();
      out->map = map;
      out->query_name = query->name;
      Frame frame;
      RgbdCalibration calib = query->calibration;
      fs::path root = query->root;
      if (query->frame) {
        frame = *query->frame;
      } else {
        progress.setStage("opening " + query->path.string());
        const auto rec = openRecording(query->path, query->options);
        if (rec->size() == 0) throw InputError(query->path, "has no frames");
        calib = rec->calibration();
        root = rec->root();
        if (!compatibleDepthCameras(map->camera, calib.depth))
          throw InputError(query->path, "has a " + cameraText(calib.depth) + " depth camera, the map was built with " +
                                            cameraText(map->camera) + ": segments and their noise depend on the camera");
        frame = rec->load(0);
        out->query_name = frame.info.name + " of " + query->path.filename().string();
      }
      if (frame.depth_raw.empty() || cv::countNonZero(frame.depth_raw) == 0)
        throw std::runtime_error(out->query_name + " has no valid depth reading: nothing to segment");
      if (progress.cancelled()) throw JobCancelled{};
      progress.setStage("extracting the query's features");
      const auto t0 = std::chrono::steady_clock::now();
      recognition::FrameProcessor processor(calib, po);
      out->query = processor.process(frame);
      out->processing_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      out->labels = processor.lastFeatures().planes.labels.clone();
      out->surface_segment = surfaceSegments(out->query, processor.lastFeatures().planes);
      if (!frame.color_registered.empty()) out->color_bgr = frame.color_registered.clone();
      if (progress.cancelled()) throw JobCancelled{};
      progress.setStage("localising");
      recognition::Recognizer recognizer(*map, ro);
      out->result = recognizer.localize(out->query);
      // The ground truth is in the query recording's world frame: it says
      // something about the map only when that is the map's frame too.
      if (frame.info.T_world_camera && map->poses_known && sameWorldFrame(map->source, root)) {
        progress.setStage("checking against the ground truth");
        out->T_map_query_gt = *frame.info.T_world_camera;
        out->truth = recognition::checkGroundTruth(*map, out->result, *out->T_map_query_gt);
        const int e = out->truth->expected_model;
        if (e >= 0)
          out->expected = recognition::explainPose(
              *map, e, out->query, map->models[size_t(e)].T_map_model.inverse() * *out->T_map_query_gt, ro);
      }
      return [this, out, query]() -> std::string {
        outcome_ = out;
        shown_query_ = query;
        pending_ = false;
        selected_ = 0;
        ++version_;
        const auto& r = out->result;
        message_ = out->query_name + ": " + r.decision;
        failed_ = false;
        return message_;
      };
    } catch (const JobCancelled&) {
      throw;
    } catch (const std::exception& e) {
      const std::string what = e.what();
      return [this, what]() -> std::string {
        pending_ = false;
        fail(what);
        throw std::runtime_error(what);  // the job reports the failure too
      };
    }
  };
  if (!model.jobs().start(kJobTitle, work)) return fail(model.jobs().lastMessage());
  message_ = "localising " + query->name + " ...";
  failed_ = false;
  pending_ = true;
  return true;
}

void StudioLocalize::update(const StudioModel& model) {
  if (!pending_ || running(model)) return;
  // Our finish functions clear pending_: the job ended without running one
  // (cancelled, or the work itself failed outside our catch).
  pending_ = false;
  message_ = model.jobs().lastMessage() + "; the shown result is the previous one";
  failed_ = true;
}

void StudioLocalize::select(int rank) {
  if (!outcome_ || outcome_->result.ranked.empty()) return;
  const int n = int(outcome_->result.ranked.size());
  const int clamped = std::clamp(rank, 0, n - 1);
  if (clamped == selected_) return;
  selected_ = clamped;
  ++version_;
}

void StudioLocalize::clear() {
  outcome_.reset();
  shown_query_.reset();
  selected_ = 0;
  ++version_;
}

const Hypothesis* StudioLocalize::selectedHypothesis() const {
  if (!outcome_ || outcome_->result.ranked.empty()) return nullptr;
  return &outcome_->result.ranked[size_t(selected_)];
}

int StudioLocalize::selectedModelId() const {
  const Hypothesis* h = selectedHypothesis();
  if (!h || h->model < 0 || size_t(h->model) >= outcome_->map->models.size()) return -1;
  return outcome_->map->models[size_t(h->model)].id;
}

const std::vector<float>& StudioLocalize::selectedSimilarity() const {
  if (similarity_version_ != version_) {
    similarity_version_ = version_;
    similarity_.clear();
    if (const Hypothesis* h = selectedHypothesis())
      similarity_ = recognition::similarityMatrix(outcome_->query, outcome_->map->models[size_t(h->model)]);
  }
  return similarity_;
}

// [SECTION] pictures

cv::Vec3b matchColorBgr(int k) {
  // Distinct hues at full saturation, in an order that keeps neighbours apart.
  static const cv::Vec3b kPalette[] = {{60, 180, 255}, {255, 160, 40}, {80, 220, 80},  {240, 80, 200},
                                       {40, 230, 230}, {255, 90, 90},  {150, 120, 255}, {90, 255, 190},
                                       {30, 120, 240}, {200, 200, 40}, {255, 200, 150}, {120, 60, 200}};
  return kPalette[size_t(k) % (sizeof kPalette / sizeof kPalette[0])];
}

cv::Mat tintedQueryImage(const LocalizeOutcome& o, const Hypothesis* h) {
  const cv::Size size = !o.labels.empty() ? o.labels.size() : o.color_bgr.size();
  if (size.area() == 0) return {};
  cv::Mat base;
  if (!o.color_bgr.empty() && o.color_bgr.size() == size) {
    cv::Mat grey;
    cv::cvtColor(o.color_bgr, grey, cv::COLOR_BGR2GRAY);
    cv::cvtColor(grey, base, cv::COLOR_GRAY2BGR);
  } else {
    base = cv::Mat(size, CV_8UC3, cv::Scalar(70, 70, 70));
  }
  base *= 0.65;  // unmatched: dim grey, so the pairs' colours stand out
  if (o.labels.empty() || !h) return base;
  int segments = 0;
  for (int sgm : o.surface_segment) segments = std::max(segments, sgm + 1);
  std::vector<int> colour_of(size_t(segments), -1);
  for (size_t k = 0; k < h->surfaces.size(); ++k) {
    const int q = h->surfaces[k].query;
    if (q >= 0 && size_t(q) < o.surface_segment.size() && o.surface_segment[size_t(q)] >= 0)
      colour_of[size_t(o.surface_segment[size_t(q)])] = int(k);
  }
  for (int v = 0; v < base.rows; ++v) {
    const int* l = o.labels.ptr<int>(v);
    cv::Vec3b* p = base.ptr<cv::Vec3b>(v);
    for (int u = 0; u < base.cols; ++u) {
      if (l[u] < 0 || size_t(l[u]) >= colour_of.size() || colour_of[size_t(l[u])] < 0) continue;
      const cv::Vec3b c = matchColorBgr(colour_of[size_t(l[u])]);
      for (int ch = 0; ch < 3; ++ch) p[u][ch] = uchar(0.45 * p[u][ch] / 0.65 + 0.55 * c[ch]);
    }
  }
  return base;
}

cv::Mat modelImage(const Map& map, int model_index, const Hypothesis* h) {
  if (model_index < 0 || size_t(model_index) >= map.models.size()) return {};
  const LocalModel& m = map.models[size_t(model_index)];
  if (m.thumbnail_jpeg.empty()) return {};
  cv::Mat img = cv::imdecode(m.thumbnail_jpeg, cv::IMREAD_COLOR);
  if (img.empty()) return {};
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, img, cv::COLOR_GRAY2BGR);
  img *= 0.65;
  const double s = double(img.cols) / std::max(1, map.camera.width);
  std::vector<int> colour_of(m.surfaces.size(), -1);
  if (h)
    for (size_t k = 0; k < h->surfaces.size(); ++k) {
      const int j = h->surfaces[k].model;
      if (j >= 0 && size_t(j) < colour_of.size()) colour_of[size_t(j)] = int(k);
    }
  cv::Mat overlay = img.clone();
  for (size_t j = 0; j < m.surfaces.size(); ++j) {
    const auto& surf = m.surfaces[j];
    if (colour_of[j] < 0) continue;
    std::vector<cv::Point> px(surf.outline_m.size());
    bool ok = true;
    for (size_t k = 0; k < surf.outline_m.size(); ++k) {
      const Eigen::Vector3f& p = surf.outline_m[k];
      if (p.z() <= 1e-3f) ok = false;
      px[k] = cv::Point(int(std::lround(s * (map.camera.fx * p.x() / p.z() + map.camera.cx))),
                        int(std::lround(s * (map.camera.fy * p.y() / p.z() + map.camera.cy))));
    }
    if (!ok) continue;
    const cv::Vec3b c = matchColorBgr(colour_of[j]);
    for (size_t t = 0; t + 2 < surf.outline_triangles.size(); t += 3) {
      if (std::max({surf.outline_triangles[t], surf.outline_triangles[t + 1], surf.outline_triangles[t + 2]}) >= px.size())
        continue;
      const cv::Point tri[3] = {px[surf.outline_triangles[t]], px[surf.outline_triangles[t + 1]],
                                px[surf.outline_triangles[t + 2]]};
      cv::fillConvexPoly(overlay, tri, 3, cv::Scalar(c[0], c[1], c[2]), cv::LINE_AA);
    }
  }
  cv::Mat out;
  cv::addWeighted(img, 0.45, overlay, 0.55, 0, out);
  // Where the overlay left the picture alone, keep it at full strength.
  cv::Mat same;
  cv::compare(overlay, img, same, cv::CMP_EQ);
  cv::cvtColor(same, same, cv::COLOR_BGR2GRAY);
  img.copyTo(out, same == 255);
  return out;
}

}  // namespace facet::ui
