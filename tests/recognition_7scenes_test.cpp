// Place recognition on 7-Scenes redkitchen (skipped without the shared
// data): the protocol's keyframe map of frames 0-499, and positive and
// unknown queries from the rest of the take.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "core/keyframes.h"
#include "core/params.h"
#include "core/recognition/map_builder.h"
#include "core/recognition/model_builder.h"
#include "core/recognition/recognizer.h"
#include "core/recording.h"
#include "recognition_support.h"
#include "test_support.h"

namespace facet {
namespace {

using namespace recognition;
using namespace rtest;
namespace fs = std::filesystem;

TEST(SevenScenesRecognition, KeyframeMapAndAPositiveQuery) {
  const fs::path dir = test::kitchenDir();
  FACET_SKIP_WITHOUT_DATA(dir);
  const auto rec = openRecording(dir, test::kitchenOptions());
  MapBuildOptions mo;
  mo.selection = "keyframes";
  mo.first = 0, mo.last = 499;
  mo.fuse_radius_m = 0;
  mo.threads = 2;
  const FrameProcessorOptions processing = frameProcessorOptionsFromParams(ParamSet{}, "HSV16S");
  const Map map = buildMap(*rec, processing, mo);
  std::vector<std::string> names;
  for (const auto& m : map.models) names.push_back(m.name);
  std::vector<std::string> expected;
  for (int f : {0, 57, 96, 127, 173, 207, 241, 276, 308, 335, 364, 399, 443, 467, 492}) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "frame-%06d", f);
    expected.push_back(buf);
  }
  ASSERT_EQ(names, expected);

  const RecognizerOptions o;
  Recognizer recognizer(map, o);
  FrameProcessor proc(rec->calibration(), processing);
  // Positives of the protocol (a keyframe within 0.5 m and 30 deg of the
  // truth) along the query half, and negatives from the stretch of the take
  // the keyframes do not cover (today all 50 such positives from 500-740 and
  // 910-995 are recognised within 0.1 m / 3 deg, and 800-900 rejected).
  for (const int frame : {500, 600, 700, 950, 830, 880}) {
    SCOPED_TRACE("7-Scenes frame " + std::to_string(frame));
    const Frame f = rec->load(size_t(frame));
    ASSERT_TRUE(f.info.T_world_camera.has_value());
    const Eigen::Isometry3d& T = *f.info.T_world_camera;
    std::set<int> positives;
    double nearest = 1e9;
    for (const auto& m : map.models) {
      const double d = (m.T_map_model.translation() - T.translation()).norm();
      if (d <= 0.5 && opticalAxisAngleDeg(m.T_map_model, T) <= 30) positives.insert(m.id);
      nearest = std::min(nearest, d);
    }
    const LocalModel query = proc.process(f);
    const RecognitionResult r = recognizer.localize(query);
    checkInvariants(r, map, query, o, "7-Scenes frame " + std::to_string(frame));
    if (frame < 800 || frame > 900) {
      ASSERT_FALSE(positives.empty()) << "the protocol calls it a positive";
      EXPECT_TRUE(r.known) << r.decision;
      EXPECT_EQ(positives.count(r.model), 1u) << r.decision;
      EXPECT_LE((r.T_map_query.translation() - T.translation()).norm(), 0.2) << r.decision;
      EXPECT_LE(rotationDeg(r.T_map_query, T), 10) << r.decision;
    } else {
      ASSERT_TRUE(positives.empty()) << "the protocol calls it unknown";
      EXPECT_FALSE(r.known) << r.decision << " (nearest keyframe " << nearest << " m)";
    }
  }
}

}  // namespace
}  // namespace facet
