// The "Localise" panel, the localisation debugger: localise the current
// frame or a file against the open map (a background job), the decision,
// the ranked hypotheses with their posteriors (Prev/Next, or [ ] and
// PageUp/PageDown while the panel has focus), and for the selected one its
// per-feature likelihood terms, the query and model images with matched
// segments in the same colour, the query x model descriptor similarity heat
// map, and, with ground truth, where the right place ranked and why its
// features did not match. State lives in StudioLocalize (ui/studio_localize.h).
// Owns the GL textures of the two images: destroy it before the context.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "render/texture.h"
#include "ui/studio_model.h"

namespace facet::ui {

class LocalisePanel {
 public:
  LocalisePanel();
  ~LocalisePanel();
  void draw(StudioModel& model);

 private:
  void uploadIfChanged(const StudioLocalize& loc);
  void drawQueryRow(StudioModel& model);
  void drawRanked(StudioLocalize& loc);
  void drawTerms(const StudioLocalize& loc);
  void drawImages(const StudioLocalize& loc);
  void drawSimilarity(const StudioLocalize& loc);
  void drawTruth(StudioLocalize& loc);

  std::string path_;  // the path field
  bool failed_only_ = true;
  int shown_tab_ = -1;  // the detail tab visible in the last frame
  std::unique_ptr<render::Texture2D> query_tex_, model_tex_;
  uint64_t uploaded_version_ = ~uint64_t(0);
  uint64_t scrolled_version_ = ~uint64_t(0);  // the ranked table followed this selection
};

}  // namespace facet::ui
