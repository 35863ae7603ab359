#include "ui/panels/feature_inspector.h"

#include <imgui.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <exception>
#include <vector>

#include "core/descriptors/descriptor_spec.h"
#include "core/features/lines.h"
#include "ui/panels/widgets.h"

namespace facet::ui {

namespace {

std::string fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char* format, ...) {
  char buf[256];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return buf;
}

std::string vec3(const Eigen::Vector3d& v, const char* f = "%.3f") {
  std::string s = "(";
  for (int k = 0; k < 3; ++k) s += fmt(f, v[k]) + (k < 2 ? ", " : ")");
  return s;
}

// The histogram as bars: dense over all cells when the descriptor has few
// (HSV16S: 48), else only the filled cells in cell order.
void drawHistogram(const descriptors::Histogram& h, const std::string& descriptor, float width) {
  if (h.empty()) {
    ImGui::TextColored(dimTextColor(), "no descriptor (too small or no colour)");
    return;
  }
  int cells = 0;
  try {
    if (!descriptor.empty()) cells = descriptors::parseDescriptor(descriptor).cells();
  } catch (const std::exception&) {
    cells = 0;
  }
  if (cells <= 0) cells = int(h.cells.back()) + 1;
  std::vector<float> bars;
  const bool dense = cells <= 256;
  if (dense) {
    bars.assign(size_t(cells), 0.f);
    for (size_t i = 0; i < h.cells.size(); ++i)
      if (int(h.cells[i]) < cells) bars[h.cells[i]] = h.weights[i];
  } else {
    bars = h.weights;
  }
  const float top = *std::max_element(bars.begin(), bars.end());
  ImGui::TextColored(dimTextColor(), "%s  %s, %d samples", descriptor.empty() ? "descriptor" : descriptor.c_str(),
                     dense ? fmt("%d cells", cells).c_str() : fmt("%zu of %d cells filled", h.cells.size(), cells).c_str(),
                     h.samples);
  ImGui::PushStyleColor(ImGuiCol_PlotHistogram, accentColor());
  ImGui::PlotHistogram("##descriptor", bars.data(), int(bars.size()), 0, nullptr, 0.f, top * 1.05f,
                       ImVec2(width, 52));
  ImGui::PopStyleColor();
}

}  // namespace

void surfaceSigmas(const recognition::ModelSurface& s, double* normal_sigma_rad, double* offset_sigma_m) {
  const Eigen::Matrix2d C = s.cov_s1_s2_rho.topLeftCorner<2, 2>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(0.5 * (C + C.transpose()), Eigen::EigenvaluesOnly);
  *normal_sigma_rad = std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
  *offset_sigma_m = std::sqrt(std::max(0.0, s.cov_s1_s2_rho(2, 2)));
}

bool drawFeatureInspector(const recognition::LocalModel& model, const FeatureRef& ref, const std::string& descriptor) {
  const bool is_surface = ref.kind == FeatureRef::Kind::Surface;
  const size_t count = is_surface ? model.surfaces.size() : model.lines.size();
  bool closed = false;
  ImGui::TextColored(accentColor(), "%s%s %d", ref.query ? "Query " : "", is_surface ? "surface" : "line", ref.index);
  ImGui::SameLine(ImGui::GetContentRegionAvail().x - 40);
  if (smallButton("Close##inspector")) closed = true;
  tooltip("Clear the picked feature (a click on empty space does too)");
  // Values are in the feature's own frame (the local model's camera).
  if (ref.query)
    ImGui::TextColored(dimTextColor(), "the query  \xc2\xb7  its camera frame");
  else
    ImGui::TextColored(dimTextColor(), "local model %d  \xc2\xb7  %s  \xc2\xb7  its frame", model.id, model.name.c_str());
  if (ref.index < 0 || size_t(ref.index) >= count) {
    errorText("This feature is no longer in the map.");
    return closed;
  }
  const float width = ImGui::GetContentRegionAvail().x;
  if (!beginPropertyTable("##feature", 84)) return closed;
  if (is_surface) {
    const recognition::ModelSurface& s = model.surfaces[size_t(ref.index)];
    double sigma_n, sigma_rho;
    surfaceSigmas(s, &sigma_n, &sigma_rho);
    propertyRow("normal n", vec3(s.n));
    propertyRow("rho", fmt("%.3f m", s.rho_m));
    propertyRow("centroid", vec3(s.centroid_m) + " m");
    propertyRow("area", fmt("%.3f m\xc2\xb2  \xc2\xb7  %d px", s.area_m2, s.pixel_count));
    propertyRow("informative", fmt("%.4g", s.informativeness));
    // 1-sigma: the font has no Greek glyphs.
    propertyRow("1-sigma", fmt("normal %.2f\xc2\xb0  \xc2\xb7  offset %.1f mm", sigma_n * 180.0 / M_PI, sigma_rho * 1e3));
    propertyRow("label", s.label.empty() ? "(none)" : s.label);
    propertyRow("ignored", s.ignored ? "yes: takes no part in recognition" : "no");
    ImGui::EndTable();
    // The covariance as a matrix, full width so its rows do not wrap.
    const Eigen::Matrix3d& C = s.cov_s1_s2_rho;
    ImGui::TextColored(dimTextColor(), "cov (s1, s2, rho)  rad\xc2\xb2, m\xc2\xb2");
    for (int r = 0; r < 3; ++r) ImGui::Text("  %9.2e  %9.2e  %9.2e", C(r, 0), C(r, 1), C(r, 2));
    drawHistogram(s.descriptor, descriptor, width);
  } else {
    const recognition::ModelLine& l = model.lines[size_t(ref.index)];
    propertyRow("p0", vec3(l.p0_m) + " m");
    propertyRow("p1", vec3(l.p1_m) + " m");
    propertyRow("direction", vec3(l.direction));
    propertyRow("length", fmt("%.3f m", l.length_m));
    propertyRow("type", features::toString(features::LineType(std::clamp(l.type, 0, 2))));
    propertyRow("support", fmt("%d px", l.support_px));
    propertyRow("1-sigma p0/p1", fmt("%.1f / %.1f mm", 1e3 * std::sqrt(std::max(0.0, l.cov_p0_m2.trace() / 3)),
                                          1e3 * std::sqrt(std::max(0.0, l.cov_p1_m2.trace() / 3))));
    propertyRow("label", l.label.empty() ? "(none)" : l.label);
    propertyRow("ignored", l.ignored ? "yes: takes no part in recognition" : "no");
    ImGui::EndTable();
  }
  return closed;
}

}  // namespace facet::ui
