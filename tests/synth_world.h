// A synthetic building shared by the tests that need ground truth
// (synth_test, planes_test): built once per test binary.
#pragma once

#include "core/camera.h"
#include "core/synth/building.h"
#include "core/synth/bvh.h"
#include "core/synth/dataset.h"

namespace facet::test {

struct SynthWorld {
  synth::BuildingPlan plan = synth::makeBuildingPlan(7);
  synth::Scene scene = synth::buildScene(plan);
  synth::Bvh bvh{scene.triangles};
  Eigen::Isometry3f pose(int place) const {
    const synth::Place& p = plan.places.at(size_t(place));
    return synth::cameraPose(p.position_m, p.yaw_rad, p.pitch_rad);
  }
};

// A registered camera pair with K for both and `units` raw depth per metre.
inline RgbdCalibration calibrationFor(const PinholeIntrinsics& K, double units) {
  RgbdCalibration c;
  c.depth = c.color = K;
  c.depth_units_per_m = units;
  return c;
}

inline const SynthWorld& synthWorld() {
  static const SynthWorld w;
  return w;
}

}  // namespace facet::test
