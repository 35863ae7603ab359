// Procedural surface appearance: the reflectance (linear RGB, 0..1) of a
// material at in-plane coordinates (u, v) in metres.
#pragma once

#include <Eigen/Core>

#include "core/synth/scene.h"

namespace facet::synth {

Eigen::Vector3f albedo(const Material& m, float u_m, float v_m);

}  // namespace facet::synth
