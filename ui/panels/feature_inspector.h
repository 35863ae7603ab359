// The picked feature's parameters, drawn inside the 3-D view as a floating
// strip (ViewportPanel places it): the surface's plane (n, rho), centroid,
// area, pixel count, informativeness, its (s1, s2, rho) covariance with the
// 1-sigma normal angle and offset, the operator's label / ignored flag and
// its descriptor histogram as a bar chart; or the line's end points, type,
// support and end-point uncertainty. ImGui only; reads, never edits.
#pragma once

#include <string>

#include "core/recognition/local_model.h"
#include "ui/map_scene.h"

namespace facet::ui {

// Draws into the current window. `model` holds the feature `ref`;
// `descriptor` is the map's descriptor name ("" = none), used to label the
// histogram. Returns true when the operator closed the inspector.
bool drawFeatureInspector(const recognition::LocalModel& model, const FeatureRef& ref,
                          const std::string& descriptor);

// The 1-sigma angle of the plane's normal (rad, worst direction: the larger
// eigenvalue of the (s1, s2) block) and of its offset (m).
void surfaceSigmas(const recognition::ModelSurface& s, double* normal_sigma_rad, double* offset_sigma_m);

}  // namespace facet::ui
